!> The types the pair sums of `sph_ac` and its Riemann and floating-body parts share:
!> the per-particle work arrays of an evaluation, the loop-invariant options and the sums of one particle.
module sph_pair_types
  use sph_kinds, only: wp
  use sph_riemann, only: riemann_eos, riemann_none
  use sph_ac_modern, only: modern_params
  implicit none
  private


  !> Per-particle quantities derived once per evaluation (slot order).
  type, public :: ac_work
     real(wp), allocatable :: prs(:)   !< P/rho^2
     real(wp), allocatable :: vol(:)   !< m/rho
     real(wp), allocatable :: rs(:)    !< tensile-correction coefficient R
     real(wp), allocatable :: best_f(:)  !< per thread: the largest |a|^2 ...
     integer, allocatable :: best_id(:)  !< ... and its particle (original index)
     !> Riemann SPH: the 4 reconstructed variables of every particle (
     !> docs/spec/riemann.md §riemann): (u, w, rho, e) non-conservative, (rho, rho u, rho w, E) conservative.
     real(wp), allocatable :: phi(:, :)
     !> corrected pressure gradient (sph_ac_modern::modern_matrices): the bulk weight beta_i
     real(wp), allocatable :: gbeta(:)
  end type ac_work

  !> Loop-invariant constants of the pair sums.
  type, public :: pair_options
     real(wp) :: h = 0.0_wp, eta2 = 0.0_wp, alpha = 0.0_wp, nu = 0.0_wp
     real(wp) :: visc_wall = 0.0_wp, cs0 = 0.0_wp, eps = 0.0_wp
     logical :: laminar = .false., repulsive = .false., kgc = .false., kc = .false., tensile = .false.
     ! Riemann SPH (docs/spec/riemann.md §riemann)
     integer :: riemann = riemann_none
     logical :: tvd = .false., compat = .false.
     real(wp) :: beta = 1.0_wp
     type(riemann_eos) :: re
     ! the low-dissipation terms of sph_ac_modern (density diffusion, corrected pressure gradient)
     logical :: modern = .false.
     type(modern_params) :: md
     ! the factor of the fluid-boundary repulsive force: 0.5 under i_compat = 1 for a BCC
     ! lattice with floating bodies (the original's vnorm_mass, docs/spec/bodies.md §body-forces)
     real(wp) :: wall_factor = 1.0_wp
     ! the fluid pair sums with the kernel in the loop (sph_ac_fused::fused_applies)
     logical :: fused = .false.
  end type pair_options

  !> The sums of one particle.
  type, public :: sums
     real(wp) :: ax = 0.0_wp, az = 0.0_wp, ar = 0.0_wp, ate = 0.0_wp
     real(wp) :: uxs = 0.0_wp, wxs = 0.0_wp, wsum = 0.0_wp
     real(wp) :: gxx = 0.0_wp, gxz = 0.0_wp, gzx = 0.0_wp, gzz = 0.0_wp
     real(wp) :: vmax = -huge(1.0_wp)
     ! Riemann SPH, conservative: volume and mass sums; the wall force, laminar
     ! viscosity and wall viscosity as accelerations (docs/spec/riemann.md §riemann)
     real(wp) :: av = 0.0_wp, am = 0.0_wp, bx = 0.0_wp, bz = 0.0_wp, lx = 0.0_wp, lz = 0.0_wp
     real(wp) :: vx = 0.0_wp, vz = 0.0_wp
     real(wp) :: tg(8) = 0.0_wp   !< MUSCL gradients (d/dx, d/dz of the 4 variables)
     ! floating particle, iBC = 1: bed friction on its body and its contacts (docs/spec/bodies.md §friction)
     real(wp) :: frx = 0.0_wp, frz = 0.0_wp
     integer :: nc = 0
  end type sums

end module sph_pair_types

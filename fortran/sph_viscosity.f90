!> Sub-particle-scale turbulence (SPS; seed Eq. 10-12; Gotoh et al. 2001,
!> Dalrymple & Rogers 2006; docs/spec/numerics.md §pairs).
!>
!> The artificial and laminar viscous terms are pair terms and live in the
!> pair loop (sph_ac); this module turns the velocity gradient of the last
!> evaluation into the SPS stress used by the next one.
module sph_viscosity
  use sph_kinds, only: wp
  use sph_types, only: sph_config, sph_state, kind_fluid
  implicit none
  private

  real(wp), parameter, public :: sps_cs = 0.12_wp     !< Smagorinsky constant C_s
  real(wp), parameter, public :: sps_ci = 0.0066_wp   !< Blin constant C_I

  public :: sps_stress

contains

  !> tau/rho = 2 nu_t (S - tr(S)/3 I) - 2/3 C_I dl^2 |S|^2 I with
  !> nu_t = (C_s dl)^2 |S|, |S| = (2 S:S)^(1/2), dl = sqrt(dx^2 + dz^2)/2
  !> (Eq. 10-12); stored divided by rho once more (tau/rho^2) for the
  !> momentum sum. Fluid particles only; the others get zero.
  subroutine sps_stress(cfg, st)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    integer :: i
    real(wp) :: dl2, sxx, szz, sxz, smag, nut, div, blin

    dl2 = 0.25_wp * (cfg%dx**2 + cfg%dz**2)
    !$omp parallel do schedule(static) private(sxx, szz, sxz, smag, nut, div, blin)
    do i = 1, st%np
       if (st%iflag(i) == 0 .or. st%kind(i) /= kind_fluid) then
          st%sps_xx(i) = 0.0_wp; st%sps_xz(i) = 0.0_wp; st%sps_zz(i) = 0.0_wp
          cycle
       end if
       sxx = st%dudx(i)
       szz = st%dwdz(i)
       sxz = 0.5_wp * (st%dudz(i) + st%dwdx(i))
       smag = sqrt(2.0_wp * (sxx * sxx + szz * szz + 2.0_wp * sxz * sxz))
       nut = sps_cs * sps_cs * dl2 * smag
       div = sxx + szz
       blin = 2.0_wp / 3.0_wp * sps_ci * dl2 * smag * smag
       st%sps_xx(i) = (2.0_wp * nut * (sxx - div / 3.0_wp) - blin) / st%rho(i)
       st%sps_zz(i) = (2.0_wp * nut * (szz - div / 3.0_wp) - blin) / st%rho(i)
       st%sps_xz(i) = 2.0_wp * nut * sxz / st%rho(i)
    end do
    !$omp end parallel do
  end subroutine sps_stress
end module sph_viscosity

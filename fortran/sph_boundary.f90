!> Boundary treatment. Dynamic boundary particles (iBC = 2; Dalrymple & Knio
!> 2001, Crespo et al. 2007; sphysics_reference.md §2.4): boundary particles
!> take part in every pair term but are not moved by the integrator; every
!> ndt_DBCPerform-th step their density is integrated too and clamped at rho0.
module sph_boundary
  use sph_kinds, only: wp
  use sph_types, only: sph_config, sph_state
  implicit none
  private

  integer, parameter, public :: bc_repulsive = 1
  integer, parameter, public :: bc_dynamic = 2

  public :: dbc_step_due, dbc_integrate_density

contains

  !> True when the step about to be taken (number itime+1) updates the
  !> densities of the dynamic boundary particles.
  pure logical function dbc_step_due(cfg, st)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(in) :: st
    dbc_step_due = (cfg%ibc == bc_dynamic) .and. (mod(st%itime + 1, max(cfg%ndt_dbc, 1)) == 0)
  end function dbc_step_due

  !> rho_b = rhoo_b + fac * drho_b/dt for boundary particles 1..nb; with
  !> `clamp`, rho_b = max(rho_b, rho0) (Hughes & Graham correction).
  subroutine dbc_integrate_density(cfg, st, fac, clamp)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    real(wp), intent(in) :: fac
    logical, intent(in) :: clamp
    integer :: i
    do i = 1, st%nb
       st%rho(i) = st%rhoo(i) + fac * st%drhodt(i)
       if (clamp) st%rho(i) = max(st%rho(i), cfg%rho0)
    end do
  end subroutine dbc_integrate_density
end module sph_boundary

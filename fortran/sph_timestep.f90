!> Variable time step (SPHysics variable_time_step; docs/spec/numerics.md §timestep).
module sph_timestep
  use sph_kinds, only: wp
  use sph_types, only: sph_config, sph_state
  implicit none
  private
  public :: variable_time_step

contains

  !> dt1 = sqrt(h/|a + g|) for the fluid particle with the largest pair force
  !> (of equal ones the first in the original order), dt2 = h/(cs_max + h
  !> visc_dt), dt_new = CFL min(dt1, dt2). csmax and imax (the original index
  !> of that particle; huge if there is none) are reductions of the rates
  !> evaluation (sph_ac), whose dw/dt already includes gravity. For the
  !> conservative Riemann formulation the particle is the one with the largest
  !> pair force |dQ/dt - M g| and dt1 = sqrt(h/(|dQ/dt|/M)).
  subroutine variable_time_step(cfg, st, csmax, imax)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    real(wp), intent(in) :: csmax
    integer, intent(in) :: imax
    integer :: s
    real(wp) :: amag

    if (imax < huge(1)) then
       s = st%slot(imax)
       amag = sqrt(st%dudt(s)**2 + st%dwdt(s)**2)
       ! Conservative Riemann SPH: the rates are forces dQ/dt (docs/spec/riemann.md §riemann): |F_k|/M_k
       if (cfg%i_riemann == 1) amag = amag / st%mass(s)
    else
       amag = cfg%g
    end if
    if (amag > 0.0_wp) then
       st%dt1 = sqrt(cfg%h / amag)
    else
       st%dt1 = huge(1.0_wp)
    end if
    st%dt2 = cfg%h / (csmax + cfg%h * st%visc_dt)
    st%dt_new = cfg%cfl * min(st%dt1, st%dt2)
  end subroutine variable_time_step
end module sph_timestep

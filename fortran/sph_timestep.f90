!> Variable time step (SPHysics variable_time_step; sphysics_reference.md §2.8).
module sph_timestep
  use sph_kinds, only: wp
  use sph_types, only: sph_config, sph_state
  implicit none
  private
  public :: variable_time_step

contains

  !> dt1 = sqrt(h/|a + g|) for the fluid particle with the largest pair force
  !> (gravity added to that particle only), dt2 = h/(cs_max + h visc_dt),
  !> dt_new = CFL min(dt1, dt2). Must be called before gravity is added.
  subroutine variable_time_step(cfg, st)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    integer :: i, imax
    real(wp) :: f2, fmax, csmax, amag

    fmax = -1.0_wp
    imax = 0
    csmax = 0.0_wp
    do i = st%nb + 1, st%np
       if (st%iflag(i) == 0) cycle
       f2 = st%dudt(i)**2 + st%dwdt(i)**2
       if (f2 > fmax) then
          fmax = f2
          imax = i
       end if
       csmax = max(csmax, st%cs(i))
    end do
    if (imax > 0) then
       amag = sqrt(st%dudt(imax)**2 + (st%dwdt(imax) - cfg%g)**2)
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

!> Variable time step (SPHysics variable_time_step; sphysics_reference.md §2.8).
module sph_timestep
  use sph_kinds, only: wp
  use sph_types, only: sph_config, sph_state, kind_fluid
  implicit none
  private
  public :: variable_time_step

contains

  !> dt1 = sqrt(h/|a + g|) for the fluid particle with the largest pair force
  !> (gravity added to that particle only; of equal ones the first in the
  !> original order), dt2 = h/(cs_max + h visc_dt), dt_new = CFL min(dt1, dt2).
  !> csmax is the reduction of the rates evaluation; f2 a work array of np
  !> entries (|a|^2 is computed once, so that the maximum is found exactly).
  !> Must be called before gravity is added.
  subroutine variable_time_step(cfg, st, csmax, f2)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    real(wp), intent(in) :: csmax
    real(wp), intent(inout) :: f2(:)
    integer :: i, imax, s
    real(wp) :: amag, fmax

    fmax = -1.0_wp
    !$omp parallel do schedule(static) reduction(max:fmax)
    do i = 1, st%np
       f2(i) = -1.0_wp
       if (st%kind(i) /= kind_fluid .or. st%iflag(i) == 0) cycle
       f2(i) = st%dudt(i)**2 + st%dwdt(i)**2
       fmax = max(fmax, f2(i))
    end do
    !$omp end parallel do
    imax = huge(1)
    if (fmax >= 0.0_wp) then
       !$omp parallel do schedule(static) reduction(min:imax)
       do i = 1, st%np
          if (f2(i) == fmax) imax = min(imax, st%id(i))
       end do
       !$omp end parallel do
    end if
    if (imax < huge(1)) then
       s = st%slot(imax)
       amag = sqrt(st%dudt(s)**2 + (st%dwdt(s) - cfg%g)**2)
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

!> Particles leaving the domain, and blow-up detection (SPHysics check_limits).
module sph_limits
  use sph_kinds, only: wp, err_ok, err_instability
  use sph_types, only: sph_config, sph_state, kind_fluid, kind_fixed
  use, intrinsic :: ieee_arithmetic, only: ieee_is_nan
  implicit none
  private
  public :: check_limits, check_stability

contains

  !> Fluid particles beyond the container (x > xmax, x < xmin, z < zmin) are
  !> flagged inactive, parked at (2 xmax, 0) with zero velocity, and counted.
  !> They never stop the run by themselves (see check_stability). In an
  !> X-periodic domain, fluid and moving boundary particles are wrapped into
  !> [xmin, xmin + period) instead.
  subroutine check_limits(st)
    type(sph_state), intent(inout) :: st
    integer :: i, lost
    real(wp) :: xend
    logical :: periodic
    periodic = (st%x_period > 0.0_wp)
    xend = st%xmin_container + st%x_period
    lost = 0
    !$omp parallel do schedule(static) reduction(+:lost)
    do i = 1, st%np
       if (st%iflag(i) == 0) cycle
       if (periodic .and. st%kind(i) /= kind_fixed) then
          ! The start-of-step position moves with the particle, so that integrators that
          ! rebuild x from it (predictor-corrector, symplectic) keep the wrap.
          if (st%x(i) >= xend) then
             st%x(i) = st%x(i) - st%x_period
             st%xo(i) = st%xo(i) - st%x_period
          else if (st%x(i) < st%xmin_container) then
             st%x(i) = st%x(i) + st%x_period
             st%xo(i) = st%xo(i) + st%x_period
          end if
       end if
       if (st%kind(i) /= kind_fluid) cycle
       if ((.not. periodic .and. (st%x(i) > st%xmax_container .or. st%x(i) < st%xmin_container)) &
            .or. st%z(i) < st%zmin_container) then
          st%iflag(i) = 0
          st%x(i) = 2.0_wp * st%xmax_container
          st%z(i) = 0.0_wp
          st%u(i) = 0.0_wp
          st%w(i) = 0.0_wp
          lost = lost + 1
       end if
    end do
    !$omp end parallel do
    st%nlost = st%nlost + lost
  end subroutine check_limits

  !> Detect a blow-up after a step: a NaN, a density outside
  !> [rho_min_ratio, rho_max_ratio] rho0, a collapsed time step, or more lost
  !> fluid than max_lost_fraction. Sets ierr, errmsg and st%err_*; the
  !> particle reported is the one with the smallest original index (1-based).
  subroutine check_stability(cfg, st, ierr, errmsg)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    integer :: i, bad, s
    real(wp) :: lo, hi

    ierr = err_ok
    lo = cfg%rho_min_ratio * cfg%rho0
    hi = cfg%rho_max_ratio * cfg%rho0
    bad = huge(1)
    !$omp parallel do schedule(static) reduction(min:bad)
    do i = 1, st%np
       if (st%iflag(i) == 0 .or. st%id(i) < st%nstart) cycle
       if (ieee_is_nan(st%x(i)) .or. ieee_is_nan(st%z(i)) .or. ieee_is_nan(st%u(i)) &
            .or. ieee_is_nan(st%w(i)) .or. ieee_is_nan(st%rho(i)) .or. &
            .not. (st%rho(i) >= lo .and. st%rho(i) <= hi)) then
          bad = min(bad, st%id(i))
       end if
    end do
    !$omp end parallel do
    if (bad < huge(1)) then
       call set_error(st, bad, ierr)
       s = st%slot(bad)
       write (errmsg, '(a,i0,a,es12.5,a,es12.5,a,es12.5,a)') 'numerical instability: particle ', bad, &
            ' has density ', st%rho(s), ' kg/m3 at x = ', st%x(s), ' m, z = ', st%z(s), ' m'
       return
    end if
    if (cfg%ivar_dt == 1 .and. (st%dt < cfg%dt_min .or. ieee_is_nan(st%dt))) then
       call set_error(st, 0, ierr)
       write (errmsg, '(a,es12.5,a,es12.5,a)') 'numerical instability: time step collapsed to ', st%dt, &
            ' s (limit ', cfg%dt_min, ' s)'
       return
    end if
    if (st%np > st%nb) then
       if (real(st%nlost, wp) > cfg%max_lost_fraction * real(st%np - st%nb, wp)) then
          call set_error(st, 0, ierr)
          write (errmsg, '(a,i0,a,i0,a)') 'numerical instability: ', st%nlost, ' of ', st%np - st%nb, &
               ' fluid particles have left the domain'
       end if
    end if
  end subroutine check_stability

  subroutine set_error(st, particle, ierr)
    type(sph_state), intent(inout) :: st
    integer, intent(in) :: particle
    integer, intent(out) :: ierr
    ierr = err_instability
    st%err_time = st%time
    st%err_step = st%itime
    st%err_particle = particle
  end subroutine set_error
end module sph_limits

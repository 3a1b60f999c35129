!> Time integration (SPHysics step_*; sphysics_reference.md §2.7).
module sph_step
  use sph_kinds, only: wp, err_ok
  use sph_types, only: sph_config, sph_state
  use sph_kernel, only: kernel_params
  use sph_divide, only: cell_list, divide
  use sph_ac, only: ac_work, ac_rates, gather_sorted
  use sph_eos, only: eos_update
  use sph_limits, only: check_limits
  use sph_timestep, only: variable_time_step
  use sph_boundary, only: dbc_step_due, dbc_integrate_density
  use sph_density_filter, only: shepard_filter
  implicit none
  private

  integer, parameter, public :: algo_predictor_corrector = 1

  !> Work space of the solver: kernel constants, cell list, sorted copies.
  type, public :: sph_work
     type(kernel_params) :: kp
     type(cell_list) :: cl
     type(ac_work) :: ac
     real(wp), allocatable :: scratch(:)
  end type sph_work

  public :: evaluate, step_predictor_corrector, apply_shepard, build_cells

contains

  !> Rebuild the cell list and sorted copies for the current positions.
  subroutine build_cells(st, wk, ierr, errmsg)
    type(sph_state), intent(inout) :: st
    type(sph_work), intent(inout) :: wk
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    call divide(wk%cl, st%x, st%z, st%iflag, 2.0_wp * wk%kp%h, 0.1_wp * wk%kp%h, &
         st%xmin_container, st%x_period, ierr, errmsg)
    if (ierr /= err_ok) return
    call gather_sorted(st, wk%cl, wk%ac)
  end subroutine build_cells

  !> One evaluation of the rates at the current state: check_limits, divide,
  !> the pair loop, the variable time step, then gravity on the fluid
  !> (SPHysics correct).
  subroutine evaluate(cfg, st, wk, ierr, errmsg)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(sph_work), intent(inout) :: wk
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    integer :: i

    call check_limits(st)
    call build_cells(st, wk, ierr, errmsg)
    if (ierr /= err_ok) return
    st%dudt = 0.0_wp; st%dwdt = 0.0_wp; st%drhodt = 0.0_wp; st%dtedt = 0.0_wp
    st%xcor = 0.0_wp; st%zcor = 0.0_wp
    call ac_rates(cfg, st, wk%kp, wk%cl, wk%ac)
    call variable_time_step(cfg, st)
    do i = st%nb + 1, st%np
       if (st%iflag(i) /= 0) st%dwdt(i) = st%dwdt(i) - cfg%g
    end do
  end subroutine evaluate

  !> Predictor-corrector (sphysics_reference.md §2.7): a half step with the
  !> rates at t^n, re-evaluation, then phi^{n+1} = 2 phi^{n+1/2} - phi^n with
  !> phi^{n+1/2} = phi^n + dt/2 dphi/dt(t^{n+1/2}). The next dt is the minimum
  !> of the two evaluations' CFL steps.
  subroutine step_predictor_corrector(cfg, st, wk, ierr, errmsg)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(sph_work), intent(inout) :: wk
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    integer :: i, n1
    real(wp) :: dt, half, ddt_p, ddt_c
    logical :: dbc

    dt = st%dt
    half = 0.5_wp * dt
    n1 = st%nb + 1
    dbc = dbc_step_due(cfg, st)
    st%xo = st%x; st%zo = st%z; st%uo = st%u; st%wo = st%w
    st%rhoo = st%rho; st%teo = st%te

    ! Predictor
    call evaluate(cfg, st, wk, ierr, errmsg)
    if (ierr /= err_ok) return
    ddt_p = st%dt_new
    !$omp parallel do schedule(static)
    do i = n1, st%np
       if (st%iflag(i) == 0) cycle
       st%rho(i) = st%rhoo(i) + half * st%drhodt(i)
       st%te(i) = st%teo(i) + half * st%dtedt(i)
       st%x(i) = st%xo(i) + half * (st%uo(i) + st%xcor(i))
       st%z(i) = st%zo(i) + half * (st%wo(i) + st%zcor(i))
       st%u(i) = st%uo(i) + half * st%dudt(i)
       st%w(i) = st%wo(i) + half * st%dwdt(i)
    end do
    !$omp end parallel do
    if (dbc) call dbc_integrate_density(cfg, st, half, .false.)
    call eos_update(cfg, st%cs0, 1, st%np, st%rho, st%p, st%cs)

    ! Corrector
    call evaluate(cfg, st, wk, ierr, errmsg)
    if (ierr /= err_ok) return
    ddt_c = st%dt_new
    !$omp parallel do schedule(static)
    do i = n1, st%np
       if (st%iflag(i) == 0) cycle
       st%rho(i) = 2.0_wp * (st%rhoo(i) + half * st%drhodt(i)) - st%rhoo(i)
       st%te(i) = 2.0_wp * (st%teo(i) + half * st%dtedt(i)) - st%teo(i)
       st%x(i) = 2.0_wp * (st%xo(i) + half * (st%u(i) + st%xcor(i))) - st%xo(i)
       st%z(i) = 2.0_wp * (st%zo(i) + half * (st%w(i) + st%zcor(i))) - st%zo(i)
       st%u(i) = 2.0_wp * (st%uo(i) + half * st%dudt(i)) - st%uo(i)
       st%w(i) = 2.0_wp * (st%wo(i) + half * st%dwdt(i)) - st%wo(i)
    end do
    !$omp end parallel do
    if (dbc) call dbc_integrate_density(cfg, st, dt, .true.)
    call eos_update(cfg, st%cs0, 1, st%np, st%rho, st%p, st%cs)

    st%time = st%time + dt
    st%itime = st%itime + 1
    if (cfg%ivar_dt == 1) st%dt = min(ddt_p, ddt_c)
  end subroutine step_predictor_corrector

  !> Shepard density filter at the current positions, then the EoS.
  subroutine apply_shepard(cfg, st, wk, ierr, errmsg)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(sph_work), intent(inout) :: wk
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    call build_cells(st, wk, ierr, errmsg)
    if (ierr /= err_ok) return
    if (.not. allocated(wk%scratch)) allocate (wk%scratch(st%np))
    if (size(wk%scratch) < st%np) then
       deallocate (wk%scratch)
       allocate (wk%scratch(st%np))
    end if
    call shepard_filter(st, wk%kp, wk%cl, wk%ac, wk%scratch)
    call eos_update(cfg, st%cs0, 1, st%np, st%rho, st%p, st%cs)
  end subroutine apply_shepard
end module sph_step

!> Time integration (SPHysics step_*; docs/spec/numerics.md §integrators):
!> predictor-corrector, Verlet, symplectic and Beeman, chosen by i_algorithm,
!> and the conservative Riemann steps of sph_step_riemann. Each evaluation
!> (sph_evaluate::evaluate) runs check_limits, the neighbour-list check (a
!> rebuild, with the particles reordered into cell order at the start of a
!> step, when a particle has moved half the skin), the pair sums with gravity,
!> and the variable time step. Prescribed boundaries are placed at the
!> times of the evaluations that follow (t + dt/2 and t + dt), their normals
!> updated for the repulsive BC.
module sph_step
  use sph_kinds, only: wp, err_ok
  use sph_types, only: sph_config, sph_state, sph_motion, kind_fluid
  use sph_evaluate, only: sph_work, evaluate, prepare_neighbours, place_boundaries, shift_step, save_start, &
       finish_step, algo_predictor_corrector, algo_verlet, algo_symplectic, algo_beeman
  use sph_step_riemann, only: step_pc_conservative, step_symplectic_conservative
  use sph_eos, only: eos_update, eos_point
  use sph_boundary, only: dbc_step_due, bc_dynamic
  use sph_floating, only: move_bodies, stage_predictor, stage_final
  use sph_riemann, only: riemann_conservative
  use sph_shift, only: shifting_off
  implicit none
  private

  ! the work space, the evaluation and the option codes, for the solver (defined in sph_evaluate)
  public :: sph_work, algo_predictor_corrector, algo_verlet, algo_symplectic, algo_beeman
  public :: evaluate, time_step, prepare_neighbours, place_boundaries, shift_step

contains

  !> One step of the configured integrator; advances st%time and st%itime.
  subroutine time_step(cfg, st, mo, wk, ierr, errmsg)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(sph_motion), intent(in) :: mo
    type(sph_work), intent(inout) :: wk
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    real(wp) :: dt
    if (cfg%i_riemann == riemann_conservative) then
       ! Conservative Riemann SPH: PC or symplectic only (sph_ini refuses the others)
       if (cfg%i_algorithm == algo_symplectic) then
          call step_symplectic_conservative(cfg, st, mo, wk, ierr, errmsg)
       else
          call step_pc_conservative(cfg, st, mo, wk, ierr, errmsg)
       end if
       return
    end if
    dt = st%dt
    select case (cfg%i_algorithm)
    case (algo_verlet)
       call step_verlet(cfg, st, mo, wk, ierr, errmsg)
    case (algo_symplectic)
       call step_symplectic(cfg, st, mo, wk, ierr, errmsg)
    case (algo_beeman)
       call step_beeman(cfg, st, mo, wk, ierr, errmsg)
    case default
       call step_predictor_corrector(cfg, st, mo, wk, ierr, errmsg)
    end select
    if (ierr == err_ok .and. cfg%i_shifting /= shifting_off) call shift_step(cfg, st, wk, dt, ierr, errmsg)
  end subroutine time_step


  !> The common first half of the predictor-corrector and symplectic steps: save the
  !> state, evaluate the rates at t^n (ddt_p: their CFL step) and move everything to
  !> t^n + dt/2 (positions with XSPH), boundaries included.
  subroutine half_step(cfg, st, mo, wk, dbc, ddt_p, ierr, errmsg)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(sph_motion), intent(in) :: mo
    type(sph_work), intent(inout) :: wk
    logical, intent(in) :: dbc
    real(wp), intent(out) :: ddt_p
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    integer :: i
    real(wp) :: half

    half = 0.5_wp * st%dt
    ddt_p = st%dt
    call evaluate(cfg, st, wk, .true., ierr, errmsg)
    if (ierr /= err_ok) return
    ddt_p = st%dt_new
    ! One pass: the state at t^n is saved (after the evaluation, whose particle
    ! bookkeeping only wraps or parks particles), the fluid and, on DBC steps, the
    ! boundary densities move to t^n + dt/2, and the EoS follows.
    !$omp parallel do schedule(static)
    do i = 1, st%np
       st%xo(i) = st%x(i); st%zo(i) = st%z(i); st%uo(i) = st%u(i); st%wo(i) = st%w(i)
       st%rhoo(i) = st%rho(i); st%teo(i) = st%te(i)
       if (st%iflag(i) == 0) cycle
       if (st%kind(i) == kind_fluid) then
          st%rho(i) = st%rhoo(i) + half * st%drhodt(i)
          st%te(i) = st%teo(i) + half * st%dtedt(i)
          st%x(i) = st%xo(i) + half * (st%uo(i) + st%xcor(i))
          st%z(i) = st%zo(i) + half * (st%wo(i) + st%zcor(i))
          st%u(i) = st%uo(i) + half * st%dudt(i)
          st%w(i) = st%wo(i) + half * st%dwdt(i)
       else if (dbc) then
          st%rho(i) = st%rhoo(i) + half * st%drhodt(i)
       end if
       call eos_point(cfg%i_eos, st%rho(i), st%te(i), cfg%b_tait, cfg%rho0, cfg%gamma, st%cs0, st%p(i), st%cs(i))
    end do
    !$omp end parallel do
    call place_boundaries(cfg, st, mo, st%time + half)
    call move_bodies(cfg, st, stage_predictor, st%dt)
  end subroutine half_step

  !> Predictor-corrector: a half step with the rates at t^n, re-evaluation,
  !> then phi^{n+1} = 2 phi^{n+1/2} - phi^n with phi^{n+1/2} = phi^n +
  !> dt/2 dphi/dt(t^{n+1/2}). The next dt is the minimum of both CFL steps.
  subroutine step_predictor_corrector(cfg, st, mo, wk, ierr, errmsg)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(sph_motion), intent(in) :: mo
    type(sph_work), intent(inout) :: wk
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    integer :: i
    real(wp) :: dt, half, ddt_p
    logical :: dbc

    dt = st%dt
    half = 0.5_wp * dt
    dbc = dbc_step_due(cfg, st)
    call half_step(cfg, st, mo, wk, dbc, ddt_p, ierr, errmsg)
    if (ierr /= err_ok) return

    call evaluate(cfg, st, wk, .false., ierr, errmsg, cfg%i_budget == 1, dbc)
    if (ierr /= err_ok) return
    !$omp parallel do schedule(static)
    do i = 1, st%np
       if (st%iflag(i) == 0) cycle
       if (st%kind(i) == kind_fluid) then
          st%rho(i) = 2.0_wp * (st%rhoo(i) + half * st%drhodt(i)) - st%rhoo(i)
          st%te(i) = 2.0_wp * (st%teo(i) + half * st%dtedt(i)) - st%teo(i)
          st%x(i) = 2.0_wp * (st%xo(i) + half * (st%u(i) + st%xcor(i))) - st%xo(i)
          st%z(i) = 2.0_wp * (st%zo(i) + half * (st%w(i) + st%zcor(i))) - st%zo(i)
          st%u(i) = 2.0_wp * (st%uo(i) + half * st%dudt(i)) - st%uo(i)
          st%w(i) = 2.0_wp * (st%wo(i) + half * st%dwdt(i)) - st%wo(i)
       else if (dbc) then
          ! DBC density with the Hughes & Graham clamp at rho0
          st%rho(i) = max(st%rhoo(i) + dt * st%drhodt(i), cfg%rho0)
       end if
       call eos_point(cfg%i_eos, st%rho(i), st%te(i), cfg%b_tait, cfg%rho0, cfg%gamma, st%cs0, st%p(i), st%cs(i))
    end do
    !$omp end parallel do
    call place_boundaries(cfg, st, mo, st%time + dt)
    call move_bodies(cfg, st, stage_final, dt)
    call finish_step(cfg, st, dt, min(ddt_p, st%dt_new))
  end subroutine step_predictor_corrector

  !> Verlet (Verlet 1967; SPHysics step_verlet): x += dt (u + xcor) +
  !> dt^2/2 a; u = u^{n-1} + 2 dt a and rho = rho^{n-1} + 2 dt drho/dt, except
  !> every ndt_VerletPerform-th step (and the first), an Euler step
  !> u = u^n + dt a that decouples the odd and even steps.
  subroutine step_verlet(cfg, st, mo, wk, ierr, errmsg)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(sph_motion), intent(in) :: mo
    type(sph_work), intent(inout) :: wk
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    integer :: i
    real(wp) :: dt, un, wn, rn
    logical :: euler

    dt = st%dt
    call evaluate(cfg, st, wk, .true., ierr, errmsg)
    if (ierr /= err_ok) return
    euler = (st%itime == 0) .or. (mod(st%itime + 1, max(cfg%ndt_verlet, 1)) == 0)
    !$omp parallel do schedule(static) private(un, wn, rn)
    do i = 1, st%np
       if (st%kind(i) /= kind_fluid .or. st%iflag(i) == 0) cycle
       st%x(i) = st%x(i) + dt * (st%u(i) + st%xcor(i)) + 0.5_wp * dt * dt * st%dudt(i)
       st%z(i) = st%z(i) + dt * (st%w(i) + st%zcor(i)) + 0.5_wp * dt * dt * st%dwdt(i)
       if (euler) then
          un = st%u(i) + dt * st%dudt(i)
          wn = st%w(i) + dt * st%dwdt(i)
          rn = st%rho(i) + dt * st%drhodt(i)
       else
          un = st%um(i) + 2.0_wp * dt * st%dudt(i)
          wn = st%wm(i) + 2.0_wp * dt * st%dwdt(i)
          rn = st%rhom(i) + 2.0_wp * dt * st%drhodt(i)
       end if
       st%um(i) = st%u(i); st%wm(i) = st%w(i); st%rhom(i) = st%rho(i)
       st%u(i) = un; st%w(i) = wn; st%rho(i) = rn
       st%te(i) = st%te(i) + dt * st%dtedt(i)
    end do
    !$omp end parallel do
    if (cfg%ibc == bc_dynamic) then
       do i = 1, st%np
          if (st%kind(i) == kind_fluid) cycle
          if (euler) then
             rn = st%rho(i) + dt * st%drhodt(i)
          else
             rn = st%rhom(i) + 2.0_wp * dt * st%drhodt(i)
          end if
          st%rhom(i) = st%rho(i)
          st%rho(i) = max(rn, cfg%rho0)
       end do
    end if
    call eos_update(cfg, st, 1, st%np)
    call place_boundaries(cfg, st, mo, st%time + dt)
    call move_bodies(cfg, st, stage_predictor, dt)
    call finish_step(cfg, st, dt, st%dt_new)
  end subroutine step_verlet

  !> Symplectic position-Verlet (Leimkuhler et al. 1996; SPHysics
  !> step_symplectic): half step as the predictor; then
  !> rho = rho^n (2 - eps dt)/(2 + eps dt) with eps = -(drho/dt)/rho at the
  !> half step, u = u^n + dt a^{n+1/2}, x = x^n + dt/2 (u^n + u^{n+1})
  !> (no XSPH in the final position).
  subroutine step_symplectic(cfg, st, mo, wk, ierr, errmsg)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(sph_motion), intent(in) :: mo
    type(sph_work), intent(inout) :: wk
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    integer :: i
    real(wp) :: dt, half, ddt_p, epsr
    logical :: dbc

    dt = st%dt
    half = 0.5_wp * dt
    dbc = dbc_step_due(cfg, st)
    call half_step(cfg, st, mo, wk, dbc, ddt_p, ierr, errmsg)
    if (ierr /= err_ok) return

    call evaluate(cfg, st, wk, .false., ierr, errmsg, cfg%i_budget == 1, dbc)
    if (ierr /= err_ok) return
    !$omp parallel do schedule(static) private(epsr)
    do i = 1, st%np
       if (st%iflag(i) == 0 .or. (.not. dbc .and. st%kind(i) /= kind_fluid)) cycle
       epsr = -st%drhodt(i) / st%rho(i)
       st%rho(i) = st%rhoo(i) * (2.0_wp - epsr * dt) / (2.0_wp + epsr * dt)
       if (st%kind(i) /= kind_fluid) then
          st%rho(i) = max(st%rho(i), cfg%rho0)
          cycle
       end if
       st%te(i) = st%teo(i) + dt * st%dtedt(i)
       st%u(i) = st%uo(i) + dt * st%dudt(i)
       st%w(i) = st%wo(i) + dt * st%dwdt(i)
       st%x(i) = st%xo(i) + half * (st%uo(i) + st%u(i))
       st%z(i) = st%zo(i) + half * (st%wo(i) + st%w(i))
    end do
    !$omp end parallel do
    call eos_update(cfg, st, 1, st%np)
    call place_boundaries(cfg, st, mo, st%time + dt)
    call move_bodies(cfg, st, stage_final, dt)
    call finish_step(cfg, st, dt, min(ddt_p, st%dt_new))
  end subroutine step_symplectic

  !> Beeman (1976) predictor-corrector (SPHysics step_beeman):
  !> x^{n+1} = x^n + dt (u^n + xcor) + dt^2 (a^{n+1} + 2 a^n)/6 (predicted with
  !> (4 a^n - a^{n-1})/6), u^{n+1} = u^n + dt (5 a^{n+1} + 8 a^n - a^{n-1})/12
  !> (predicted with 3/2 a^n - 1/2 a^{n-1}); the density likewise.
  subroutine step_beeman(cfg, st, mo, wk, ierr, errmsg)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(sph_motion), intent(in) :: mo
    type(sph_work), intent(inout) :: wk
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    integer :: i
    real(wp) :: dt, dt2, ddt_p
    logical :: dbc

    dt = st%dt
    dt2 = dt * dt
    dbc = dbc_step_due(cfg, st)
    if (allocated(wk%au)) then
       if (size(wk%au) /= st%np) deallocate (wk%au, wk%aw, wk%arho)
    end if
    if (.not. allocated(wk%au)) allocate (wk%au(st%np), wk%aw(st%np), wk%arho(st%np))
    call save_start(st)
    call evaluate(cfg, st, wk, .true., ierr, errmsg)
    if (ierr /= err_ok) return
    ddt_p = st%dt_new
    if (st%itime == 0) then
       st%dudt_m = st%dudt; st%dwdt_m = st%dwdt; st%drhodt_m = st%drhodt
    end if
    wk%au = st%dudt; wk%aw = st%dwdt; wk%arho = st%drhodt
    !$omp parallel do schedule(static)
    do i = 1, st%np
       if (st%iflag(i) == 0 .or. (.not. dbc .and. st%kind(i) /= kind_fluid)) cycle
       st%rho(i) = st%rhoo(i) + dt * (1.5_wp * wk%arho(i) - 0.5_wp * st%drhodt_m(i))
       if (st%kind(i) /= kind_fluid) cycle
       st%x(i) = st%xo(i) + dt * (st%uo(i) + st%xcor(i)) + dt2 * (4.0_wp * wk%au(i) - st%dudt_m(i)) / 6.0_wp
       st%z(i) = st%zo(i) + dt * (st%wo(i) + st%zcor(i)) + dt2 * (4.0_wp * wk%aw(i) - st%dwdt_m(i)) / 6.0_wp
       st%u(i) = st%uo(i) + dt * (1.5_wp * wk%au(i) - 0.5_wp * st%dudt_m(i))
       st%w(i) = st%wo(i) + dt * (1.5_wp * wk%aw(i) - 0.5_wp * st%dwdt_m(i))
       st%te(i) = st%teo(i) + dt * st%dtedt(i)
    end do
    !$omp end parallel do
    call eos_update(cfg, st, 1, st%np)
    call place_boundaries(cfg, st, mo, st%time + dt)
    call move_bodies(cfg, st, stage_predictor, dt)

    call evaluate(cfg, st, wk, .false., ierr, errmsg)
    if (ierr /= err_ok) return
    !$omp parallel do schedule(static)
    do i = 1, st%np
       if (st%iflag(i) == 0 .or. (.not. dbc .and. st%kind(i) /= kind_fluid)) cycle
       st%rho(i) = st%rhoo(i) + dt * (5.0_wp * st%drhodt(i) + 8.0_wp * wk%arho(i) - st%drhodt_m(i)) / 12.0_wp
       if (st%kind(i) /= kind_fluid) then
          st%rho(i) = max(st%rho(i), cfg%rho0)
          cycle
       end if
       st%x(i) = st%x(i) + dt2 * (st%dudt(i) - 2.0_wp * wk%au(i) + st%dudt_m(i)) / 6.0_wp
       st%z(i) = st%z(i) + dt2 * (st%dwdt(i) - 2.0_wp * wk%aw(i) + st%dwdt_m(i)) / 6.0_wp
       st%u(i) = st%uo(i) + dt * (5.0_wp * st%dudt(i) + 8.0_wp * wk%au(i) - st%dudt_m(i)) / 12.0_wp
       st%w(i) = st%wo(i) + dt * (5.0_wp * st%dwdt(i) + 8.0_wp * wk%aw(i) - st%dwdt_m(i)) / 12.0_wp
    end do
    !$omp end parallel do
    st%dudt_m = wk%au; st%dwdt_m = wk%aw; st%drhodt_m = wk%arho
    call eos_update(cfg, st, 1, st%np)
    call move_bodies(cfg, st, stage_final, dt)
    call finish_step(cfg, st, dt, min(ddt_p, st%dt_new))
  end subroutine step_beeman
end module sph_step

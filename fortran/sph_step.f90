!> Time integration (SPHysics step_*; docs/spec/numerics.md §integrators):
!> predictor-corrector, Verlet, symplectic and Beeman, chosen by i_algorithm.
!> Each evaluation (`evaluate`) runs check_limits, the neighbour-list check (a
!> rebuild, with the particles reordered into cell order at the start of a
!> step, when a particle has moved half the skin), the pair sums with gravity,
!> and the variable time step. Prescribed boundaries are placed at the
!> times of the evaluations that follow (t + dt/2 and t + dt), their normals
!> updated for the repulsive BC.
module sph_step
  use sph_kinds, only: wp, err_ok, err_capacity
  use sph_types, only: sph_config, sph_state, sph_motion, kind_fluid
  use sph_kernel, only: kernel_params
  use sph_divide, only: cell_grid, bin_particles, reorder_state, ensure_real
  use sph_neighbours, only: neighbour_list, build_list, list_is_stale, list_interaction
  use sph_ac, only: ac_work, ac_rates, derived_fields, kc_gradient, visc_laminar_sps
  use sph_gradients, only: kgc_matrices
  use sph_viscosity, only: sps_stress
  use sph_sps_dynamic, only: sps_dynamic_work, sps_dynamic_stress, sps_dynamic
  use sph_eos, only: eos_update, eos_point
  use sph_limits, only: check_limits
  use sph_timestep, only: variable_time_step
  use sph_boundary, only: dbc_step_due, update_normals, bc_repulsive, bc_dynamic
  use sph_moving, only: move_boundaries, has_motion, has_wedge
  use sph_floating, only: move_bodies, stage_predictor, stage_final
  use sph_riemann, only: riemann_conservative
  use sph_budget, only: budget_work, budget_accumulate
  use sph_shift, only: shift_work, shift_particles, shifting_off
  use sph_decomp, only: decomp_t, decomp_refresh, decomp_rebuild, decomp_reduce_rates, decomp_refresh_kgc
  use sph_ac_modern, only: modern_matrices, pgrad_standard
  implicit none
  private

  integer, parameter, public :: algo_predictor_corrector = 1
  integer, parameter, public :: algo_verlet = 2
  integer, parameter, public :: algo_symplectic = 3
  integer, parameter, public :: algo_beeman = 4

  !> Work space of the solver: kernel constants, cell grid, neighbour list,
  !> derived fields and the integrators' scratch arrays (all in slot order).
  type, public :: sph_work
     type(kernel_params) :: kp
     type(cell_grid) :: cg
     type(neighbour_list) :: nl
     type(ac_work) :: ac
     real(wp), allocatable :: scratch(:)
     real(wp), allocatable :: au(:), aw(:), arho(:)   !< Beeman: rates at t^n
     integer, allocatable :: perm(:), itmp(:)         !< reorder work arrays
     real(wp), allocatable :: tmp(:)
     integer :: reorders = 0                          !< in-place reorders so far
     type(budget_work) :: bg                          !< energy budget (cfg%i_budget = 1 only)
     type(shift_work) :: sh                           !< particle shifting scratch (cfg%i_shifting /= 0)
     type(sps_dynamic_work) :: sd                     !< dynamic SPS (cfg%i_sps = 1 only)
     type(decomp_t) :: dc                             !< MPI slabs (sph_decomp; inactive when serial)
  end type sph_work

  public :: evaluate, time_step, prepare_neighbours, place_boundaries, shift_step

contains

  !> Make the neighbour list valid for the current positions: rebuild it when
  !> some particle has moved more than half the skin. With `reorder`, the
  !> particles are first permuted in place into cell order (only at the start
  !> of a step, when no integrator holds slot-indexed scratch values).
  subroutine prepare_neighbours(cfg, st, wk, reorder, ierr, errmsg)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(sph_work), intent(inout) :: wk
    logical, intent(in) :: reorder
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    real(wp) :: rc, support
    logical :: stale
    ierr = err_ok
    if (wk%dc%active) then
       call decomp_refresh(wk%dc, st, wk%nl, stale)   ! ghosts, parked particles, agreed staleness
    else
       stale = list_is_stale(wk%nl, st)
    end if
    if (.not. stale) return
    support = 2.0_wp * wk%kp%h
    rc = (1.0_wp + cfg%skin) * support
    ! A short X-periodic domain needs three cell columns: the skin shrinks to fit.
    if (st%x_period > 0.0_wp) rc = min(rc, (1.0_wp - 1.0e-9_wp) * st%x_period / 3.0_wp)
    if (.not. (rc > support)) then
       ierr = err_capacity
       write (errmsg, '(a,es12.5,a,es12.5,a)') 'the X-periodic length ', st%x_period, &
            ' m is not longer than three cells of ', support, ' m (= 2h): not supported'
       return
    end if
    if (wk%dc%active) then
       call decomp_rebuild(wk%dc, st, wk%cg, rc, 0.1_wp * wk%kp%h, reorder, wk%perm, wk%tmp, wk%itmp, ierr, errmsg)
       if (ierr /= err_ok) return
       if (reorder) wk%reorders = wk%reorders + 1
    else
       call bin_particles(wk%cg, st%x, st%z, st%iflag, rc, 0.1_wp * wk%kp%h, &
            st%xmin_container, st%x_period, ierr, errmsg)
       if (ierr /= err_ok) return
       if (reorder) then
          call reorder_state(st, wk%cg, wk%perm, wk%tmp, wk%itmp)
          wk%reorders = wk%reorders + 1
       end if
    end if
    call build_list(wk%nl, wk%cg, st, list_interaction, cfg%ibc == bc_dynamic, rc, rc - support)
  end subroutine prepare_neighbours

  !> One evaluation of the rates at the current state (SPHysics ac + correct).
  !> `reorder`: the particles may be permuted into cell order first. `budget`
  !> (the half-step evaluation of PC and symplectic with cfg%i_budget = 1): add
  !> the works of this step to the energy budget (sph_budget), from the state
  !> and the lagged SPS stresses the rates were computed from; `dbc`: the
  !> boundary densities are integrated in this step.
  subroutine evaluate(cfg, st, wk, reorder, ierr, errmsg, budget, dbc)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(sph_work), intent(inout) :: wk
    logical, intent(in) :: reorder
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    logical, intent(in), optional :: budget, dbc
    real(wp) :: vmax, csmax
    integer :: imax

    call check_limits(st)
    call prepare_neighbours(cfg, st, wk, reorder, ierr, errmsg)
    if (ierr /= err_ok) return
    call derived_fields(st, wk%ac)
    if (cfg%i_kernel_correction == kc_gradient) then
       call kgc_matrices(cfg, st, wk%kp, wk%nl, wk%ac)
       if (wk%dc%active) call decomp_refresh_kgc(wk%dc, st)
    end if
    if (cfg%i_pressure_gradient /= pgrad_standard) call modern_matrices(cfg, st, wk%kp, wk%nl, wk%ac%vol, wk%ac%gbeta)
    call ac_rates(cfg, st, wk%kp, wk%nl, wk%ac, vmax, csmax, imax)
    if (wk%dc%active) call decomp_reduce_rates(wk%dc, st, wk%ac%best_f, vmax, csmax, imax)
    st%visc_dt = vmax
    if (present(budget) .and. present(dbc)) then
       if (budget) call budget_accumulate(cfg, st, wk%kp, wk%nl, wk%ac%prs, wk%ac%vol, wk%ac%rs, wk%ac%gbeta, &
            dbc, wk%bg)
    end if
    if (cfg%i_viscos == visc_laminar_sps) then
       if (cfg%i_sps == sps_dynamic) then
          call sps_dynamic_stress(cfg, st, wk%kp, wk%nl, wk%ac, wk%sd)
       else
          call sps_stress(cfg, st)
       end if
    end if
    call variable_time_step(cfg, st, csmax, imax)
  end subroutine evaluate

  !> Put the prescribed boundaries where they are at time t.
  subroutine place_boundaries(cfg, st, mo, t)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(sph_motion), intent(in) :: mo
    real(wp), intent(in) :: t
    if (.not. has_motion(mo)) return
    call move_boundaries(mo, st, t)
    if (cfg%ibc == bc_repulsive .and. st%nbfm > st%nbf .and. cfg%i_compat == 1 .and. has_wedge(mo)) then
       ! SPHysics computes the wedge normals once (getdata) and never updates them (docs/spec/motion.md §wedge)
       call update_normals(st, st%nbf + 1, mo%wedge_first - 1)
       call update_normals(st, mo%wedge_last + 1, st%nbfm)
       return
    end if
    if (cfg%ibc == bc_repulsive .and. st%nbfm > st%nbf) call update_normals(st, st%nbf + 1, st%nbfm)
  end subroutine place_boundaries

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

  !> Particle shifting (sph_shift) after a step of length dt: the list is made
  !> valid for the new positions first. A rebuild here may reorder the particles:
  !> the end of a step is the start of the next one (no integrator holds
  !> slot-indexed scratch values between steps), and without it the rebuilds that
  !> the shift triggers would leave the particles out of cell order for good.
  subroutine shift_step(cfg, st, wk, dt, ierr, errmsg)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(sph_work), intent(inout) :: wk
    real(wp), intent(in) :: dt
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    call prepare_neighbours(cfg, st, wk, .true., ierr, errmsg)
    if (ierr /= err_ok) return
    call shift_particles(cfg, st, wk%kp, wk%nl, wk%sh, dt, cfg%i_budget == 1, wk%bg, ierr, errmsg)
  end subroutine shift_step

  subroutine save_start(st)
    type(sph_state), intent(inout) :: st
    st%xo = st%x; st%zo = st%z; st%uo = st%u; st%wo = st%w
    st%rhoo = st%rho; st%teo = st%te
  end subroutine save_start

  subroutine finish_step(cfg, st, dt, dt_next)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    real(wp), intent(in) :: dt, dt_next
    if (cfg%i_compat == 1 .and. cfg%ivar_dt == 1 .and. (cfg%i_algorithm == algo_predictor_corrector &
         .or. cfg%i_algorithm == algo_symplectic)) then
       ! SPHysics' clock (docs/spec/clocks.md §loop step 3): its PC and symplectic steps
       ! replace dt by the next step's before `time += dt`, so the clock runs ahead of the
       ! integrated time by dt_{n+1} - dt_1 (behind when the input dt is the larger)
       st%time = st%time + dt_next
    else
       st%time = st%time + dt
    end if
    st%itime = st%itime + 1
    if (cfg%ivar_dt == 1) st%dt = dt_next
  end subroutine finish_step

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
  !> Conservative Riemann SPH (docs/spec/riemann.md §riemann): the derived fields
  !> of particle i from its conserved variables: rho = M/V, v = Q/M,
  !> e = (VE)/M - |v|^2/2, then p and cs.
  pure subroutine derive_conservative(cfg, st, i, qx, qz, en)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    integer, intent(in) :: i
    real(wp), intent(in) :: qx, qz, en
    st%rho(i) = st%mass(i) / st%vol(i)
    st%u(i) = qx / st%mass(i)
    st%w(i) = qz / st%mass(i)
    st%te(i) = en / st%mass(i) - 0.5_wp * (st%u(i)**2 + st%w(i)**2)
    call eos_point(cfg%i_eos, st%rho(i), st%te(i), cfg%b_tait, cfg%rho0, cfg%gamma, st%cs0, st%p(i), st%cs(i))
  end subroutine derive_conservative

  !> The first half of the conservative predictor-corrector and symplectic
  !> steps (docs/spec/riemann.md §riemann): evaluate at t^n, save the state and move V, M, Q = Mv,
  !> VE = M (e + |v|^2/2) and x (with XSPH) of the fluid to t^n + dt/2.
  subroutine half_step_conservative(cfg, st, mo, wk, ddt_p, ierr, errmsg)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(sph_motion), intent(in) :: mo
    type(sph_work), intent(inout) :: wk
    real(wp), intent(out) :: ddt_p
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    integer :: i
    real(wp) :: half, qx, qz, en

    half = 0.5_wp * st%dt
    ddt_p = st%dt
    call evaluate(cfg, st, wk, .true., ierr, errmsg)
    if (ierr /= err_ok) return
    ddt_p = st%dt_new
    !$omp parallel do schedule(static) private(qx, qz, en)
    do i = 1, st%np
       st%xo(i) = st%x(i); st%zo(i) = st%z(i); st%uo(i) = st%u(i); st%wo(i) = st%w(i)
       st%rhoo(i) = st%rho(i); st%teo(i) = st%te(i); st%volo(i) = st%vol(i); st%masso(i) = st%mass(i)
       if (st%iflag(i) == 0 .or. st%kind(i) /= kind_fluid) cycle
       qx = st%masso(i) * st%uo(i) + half * st%dudt(i)
       qz = st%masso(i) * st%wo(i) + half * st%dwdt(i)
       en = st%masso(i) * (st%teo(i) + 0.5_wp * (st%uo(i)**2 + st%wo(i)**2)) + half * st%dtedt(i)
       st%vol(i) = st%volo(i) + half * st%dvoldt(i)
       st%mass(i) = st%masso(i) + half * st%dmassdt(i)
       st%x(i) = st%xo(i) + half * (st%uo(i) + st%xcor(i))
       st%z(i) = st%zo(i) + half * (st%wo(i) + st%zcor(i))
       call derive_conservative(cfg, st, i, qx, qz, en)
    end do
    !$omp end parallel do
    call place_boundaries(cfg, st, mo, st%time + half)
    call move_bodies(cfg, st, stage_predictor, st%dt)   ! forces of the first evaluation (docs/spec/bodies.md §bodies)
  end subroutine half_step_conservative

  !> Conservative predictor-corrector (docs/spec/riemann.md §riemann): phi^{n+1} = 2 phi^{n+1/2} - phi^n
  !> for V, M, Q, VE and x (with XSPH), phi^{n+1/2} from the rates at the half step.
  subroutine step_pc_conservative(cfg, st, mo, wk, ierr, errmsg)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(sph_motion), intent(in) :: mo
    type(sph_work), intent(inout) :: wk
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    integer :: i
    real(wp) :: dt, half, ddt_p, qx, qz, en, qxo, qzo, eno

    dt = st%dt
    half = 0.5_wp * dt
    call half_step_conservative(cfg, st, mo, wk, ddt_p, ierr, errmsg)
    if (ierr /= err_ok) return
    call evaluate(cfg, st, wk, .false., ierr, errmsg)
    if (ierr /= err_ok) return
    !$omp parallel do schedule(static) private(qx, qz, en, qxo, qzo, eno)
    do i = 1, st%np
       if (st%iflag(i) == 0 .or. st%kind(i) /= kind_fluid) cycle
       qxo = st%masso(i) * st%uo(i)
       qzo = st%masso(i) * st%wo(i)
       eno = st%masso(i) * (st%teo(i) + 0.5_wp * (st%uo(i)**2 + st%wo(i)**2))
       qx = 2.0_wp * (qxo + half * st%dudt(i)) - qxo
       qz = 2.0_wp * (qzo + half * st%dwdt(i)) - qzo
       en = 2.0_wp * (eno + half * st%dtedt(i)) - eno
       st%vol(i) = 2.0_wp * (st%volo(i) + half * st%dvoldt(i)) - st%volo(i)
       st%mass(i) = 2.0_wp * (st%masso(i) + half * st%dmassdt(i)) - st%masso(i)
       st%x(i) = 2.0_wp * (st%xo(i) + half * (st%u(i) + st%xcor(i))) - st%xo(i)
       st%z(i) = 2.0_wp * (st%zo(i) + half * (st%w(i) + st%zcor(i))) - st%zo(i)
       call derive_conservative(cfg, st, i, qx, qz, en)
    end do
    !$omp end parallel do
    call place_boundaries(cfg, st, mo, st%time + dt)
    call move_bodies(cfg, st, stage_final, dt)
    call finish_step(cfg, st, dt, min(ddt_p, st%dt_new))
  end subroutine step_pc_conservative

  !> Conservative symplectic step (docs/spec/riemann.md §riemann): after the half step,
  !> V = V^n (2 + eps_V dt)/(2 - eps_V dt) with eps_V = (dV/dt)/V at the half step,
  !> M = M^n (2 M' + dt dM/dt)/(2 M' - dt dM/dt) (M' at the half step),
  !> Q = Q^n + dt dQ/dt, x = x^n + dt/2 (v^n + v^{n+1}) (no XSPH), VE = (VE)' + dt/2 d(VE)/dt.
  subroutine step_symplectic_conservative(cfg, st, mo, wk, ierr, errmsg)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(sph_motion), intent(in) :: mo
    type(sph_work), intent(inout) :: wk
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    integer :: i
    real(wp) :: dt, half, ddt_p, qx, qz, en, epsv, mh

    dt = st%dt
    half = 0.5_wp * dt
    call half_step_conservative(cfg, st, mo, wk, ddt_p, ierr, errmsg)
    if (ierr /= err_ok) return
    call evaluate(cfg, st, wk, .false., ierr, errmsg)
    if (ierr /= err_ok) return
    !$omp parallel do schedule(static) private(qx, qz, en, epsv, mh)
    do i = 1, st%np
       if (st%iflag(i) == 0 .or. st%kind(i) /= kind_fluid) cycle
       mh = st%mass(i)
       en = mh * (st%te(i) + 0.5_wp * (st%u(i)**2 + st%w(i)**2)) + half * st%dtedt(i)
       epsv = st%dvoldt(i) / st%vol(i)
       st%vol(i) = st%volo(i) * (2.0_wp + epsv * dt) / (2.0_wp - epsv * dt)
       st%mass(i) = st%masso(i) * (2.0_wp * mh + st%dmassdt(i) * dt) / (2.0_wp * mh - st%dmassdt(i) * dt)
       qx = st%masso(i) * st%uo(i) + dt * st%dudt(i)
       qz = st%masso(i) * st%wo(i) + dt * st%dwdt(i)
       st%x(i) = st%xo(i) + half * (st%uo(i) + qx / st%mass(i))
       st%z(i) = st%zo(i) + half * (st%wo(i) + qz / st%mass(i))
       call derive_conservative(cfg, st, i, qx, qz, en)
    end do
    !$omp end parallel do
    call place_boundaries(cfg, st, mo, st%time + dt)
    call move_bodies(cfg, st, stage_final, dt)
    call finish_step(cfg, st, dt, min(ddt_p, st%dt_new))
  end subroutine step_symplectic_conservative
end module sph_step

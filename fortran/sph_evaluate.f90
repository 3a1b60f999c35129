!> One evaluation of the rates and what the integrators of sph_step and
!> sph_step_riemann share (docs/spec/numerics.md §integrators): the solver's
!> work space, the neighbour-list check (a rebuild, with the particles reordered
!> into cell order at the start of a step, when a particle has moved half the
!> skin), the evaluation (check_limits, the pair sums with gravity and the
!> variable time step), the placing of the prescribed boundaries (their normals
!> updated for the repulsive BC), particle shifting after a step, and the clock.
module sph_evaluate
  use sph_kinds, only: wp, err_ok, err_capacity
  use sph_types, only: sph_config, sph_state, sph_motion
  use sph_kernel, only: kernel_params
  use sph_divide, only: cell_grid, bin_particles, reorder_state
  use sph_neighbours, only: neighbour_list, build_list, list_is_stale, list_interaction
  use sph_ac, only: ac_work, ac_rates, derived_fields, kc_gradient, visc_laminar_sps
  use sph_gradients, only: kgc_matrices
  use sph_viscosity, only: sps_stress
  use sph_sps_dynamic, only: sps_dynamic_work, sps_dynamic_stress, sps_dynamic
  use sph_limits, only: check_limits
  use sph_timestep, only: variable_time_step
  use sph_boundary, only: update_normals, bc_repulsive, bc_dynamic
  use sph_moving, only: move_boundaries, has_motion, has_wedge
  use sph_budget, only: budget_work, budget_accumulate
  use sph_shift, only: shift_work, shift_particles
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

  public :: evaluate, prepare_neighbours, place_boundaries, shift_step, save_start, finish_step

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
end module sph_evaluate

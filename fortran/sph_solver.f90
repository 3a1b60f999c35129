!> A solver instance: configuration, particles, motion and work space of one
!> run, and the operations on it (SPHysics' main loop). Nothing here is
!> module state, so any number of runs can live in one process.
module sph_solver
  use sph_kinds, only: wp, err_ok, err_setup
  use sph_types, only: sph_config, sph_state, sph_motion
  use sph_step, only: sph_work, evaluate, time_step, prepare_neighbours
  use sph_ini, only: state_allocate, state_initialise
  use sph_limits, only: check_stability
  use sph_density_filter, only: filter_none, filter_mls, shepard_filter, mls_filter
  use sph_gradients, only: velocity_gradients, kgc_matrices
  use sph_ac, only: derived_fields, kc_gradient
  use sph_eos, only: eos_update
  use sph_divide, only: ensure_real
  use sph_budget, only: budget_filter_jump, budget_reset
  use sph_decomp, only: decomp_agree_stop, decomp_check_stability, decomp_refresh_kgc
  implicit none
  private

  type, public :: solver_t
     type(sph_config) :: cfg
     type(sph_state) :: st
     type(sph_motion) :: mo
     type(sph_work) :: wk
     logical :: ready = .false.
     logical :: filter_pending = .false.
     !> Set (to nonzero) from another thread to end `solver_advance` before its
     !> next step, e.g. by a signal handler; read and written with omp atomic.
     integer :: stop_request = 0
  end type solver_t

  public :: solver_allocate, solver_initialise, solver_advance, solver_filter, solver_vorticity
  public :: solver_evaluate, solver_require_ready, solver_invalidate, solver_request_stop
  public :: solver_flush_filter

contains

  !> Allocate the particle arrays (np particles, nb boundary, nbf fixed, nbfm - nbf moving).
  subroutine solver_allocate(s, np, nb, nbf, nbfm, ierr, errmsg)
    type(solver_t), intent(inout) :: s
    integer, intent(in) :: np, nb, nbf, nbfm
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    s%ready = .false.
    s%wk = sph_work()
    call state_allocate(s%st, np, nb, nbf, nbfm, ierr, errmsg)
  end subroutine solver_allocate

  !> Validate the configuration and finish the state (SPHysics ini).
  subroutine solver_initialise(s, ierr, errmsg)
    type(solver_t), intent(inout) :: s
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    s%wk = sph_work()
    call state_initialise(s%cfg, s%st, s%wk, ierr, errmsg)
    call budget_reset(s%wk%bg, s%st)
    s%ready = (ierr == err_ok)
    s%filter_pending = .false.
  end subroutine solver_initialise

  !> The neighbour list no longer matches the positions (they were set from outside).
  subroutine solver_invalidate(s)
    type(solver_t), intent(inout) :: s
    s%wk%nl%valid = .false.
  end subroutine solver_invalidate

  logical function solver_require_ready(s, ierr, errmsg) result(ok)
    type(solver_t), intent(in) :: s
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    ok = s%ready
    ierr = err_ok
    if (.not. ok) then
       ierr = err_setup
       errmsg = 'the run is not initialised: allocate and initialise it first'
    end if
  end function solver_require_ready

  !> Ask a running `solver_advance` (in another thread) to return before its next
  !> step (flag /= 0), or clear the request (flag = 0).
  subroutine solver_request_stop(s, flag)
    type(solver_t), intent(inout) :: s
    integer, intent(in) :: flag
    !$omp atomic write
    s%stop_request = flag
  end subroutine solver_request_stop

  !> The time loop: take steps while time < t_end, at most max_steps of them,
  !> and no further once a stop is requested (`solver_request_stop`; the request
  !> stays set until cleared). Applies the density filter every ndt_filter steps
  !> and checks for blow-up after every step. nsteps returns the steps taken.
  subroutine solver_advance(s, t_end, max_steps, nsteps, ierr, errmsg)
    type(solver_t), intent(inout) :: s
    real(wp), intent(in) :: t_end
    integer, intent(in) :: max_steps
    integer, intent(out) :: nsteps
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    integer :: stop_now
    nsteps = 0
    if (.not. solver_require_ready(s, ierr, errmsg)) return
    do while (s%st%time < t_end .and. nsteps < max_steps)
       !$omp atomic read
       stop_now = s%stop_request
       if (s%wk%dc%active) stop_now = decomp_agree_stop(s%wk%dc, stop_now)   ! all ranks stop together
       if (stop_now /= 0) return
       ! SPHysics filters after the outputs of a step: a filter due after the last
       ! step is applied at the start of the next one, so that the outputs written
       ! between calls see the unfiltered state, as in the original.
       if (s%filter_pending) then
          s%filter_pending = .false.
          call solver_filter(s, ierr, errmsg)
          if (ierr /= err_ok) then
             call note_error(s)
             return
          end if
       end if
       call time_step(s%cfg, s%st, s%mo, s%wk, ierr, errmsg)
       if (ierr /= err_ok) then
          call note_error(s)
          return
       end if
       nsteps = nsteps + 1
       if (s%cfg%i_density_filter /= filter_none) then
          s%filter_pending = (mod(s%st%itime, s%cfg%ndt_filter) == 0)
       end if
       if (s%wk%dc%active) then
          call decomp_check_stability(s%wk%dc, s%cfg, s%st, ierr, errmsg)   ! agreed by all ranks
       else
          call check_stability(s%cfg, s%st, ierr, errmsg)
       end if
       if (ierr /= err_ok) return
    end do
  end subroutine solver_advance

  !> The configured density filter (Shepard, seed Eq. 13, or MLS) at the
  !> current positions, then the EoS.
  subroutine solver_filter(s, ierr, errmsg)
    type(solver_t), intent(inout) :: s
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    real(wp) :: e_before
    call prepare_pair_sums(s, ierr, errmsg)
    if (ierr /= err_ok) return
    e_before = 0.0_wp
    if (s%cfg%i_budget == 1) call budget_filter_jump(s%cfg, s%st, s%wk%kp%h, s%wk%bg, 0, e_before)
    call ensure_real(s%wk%scratch, s%st%np)
    if (s%cfg%i_density_filter == filter_mls) then
       call mls_filter(s%st, s%wk%kp, s%wk%nl, s%wk%ac, s%wk%scratch)
    else
       call shepard_filter(s%st, s%wk%kp, s%wk%nl, s%wk%ac, s%wk%scratch)
    end if
    call eos_update(s%cfg, s%st, 1, s%st%np)
    if (s%cfg%i_budget == 1) call budget_filter_jump(s%cfg, s%st, s%wk%kp%h, s%wk%bg, 1, e_before)
  end subroutine solver_filter

  !> Apply now a density filter that is due after the last step (normally applied
  !> at the start of the next `solver_advance`), so that outputs written after the
  !> filter of a step (SPHysics' DETPART, docs/spec/clocks.md §loop items 5-7) see
  !> the filtered state. `applied` tells whether one was due.
  subroutine solver_flush_filter(s, applied, ierr, errmsg)
    type(solver_t), intent(inout) :: s
    logical, intent(out) :: applied
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    applied = .false.
    if (.not. solver_require_ready(s, ierr, errmsg)) return
    if (.not. s%filter_pending) return
    s%filter_pending = .false.
    applied = .true.
    call solver_filter(s, ierr, errmsg)
    if (ierr /= err_ok) call note_error(s)
  end subroutine solver_flush_filter

  !> Velocity gradients and vorticity (seed Eq. 14) at the current state.
  subroutine solver_vorticity(s, ierr, errmsg)
    type(solver_t), intent(inout) :: s
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    call prepare_pair_sums(s, ierr, errmsg)
    if (ierr /= err_ok) return
    if (s%cfg%i_kernel_correction == kc_gradient) then
       call kgc_matrices(s%cfg, s%st, s%wk%kp, s%wk%nl, s%wk%ac)
       if (s%wk%dc%active) call decomp_refresh_kgc(s%wk%dc, s%st)
    end if
    call velocity_gradients(s%cfg, s%st, s%wk%kp, s%wk%nl, s%wk%ac)
  end subroutine solver_vorticity

  !> The rates at the current state, without stepping.
  subroutine solver_evaluate(s, ierr, errmsg)
    type(solver_t), intent(inout) :: s
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    call evaluate(s%cfg, s%st, s%wk, .false., ierr, errmsg)
  end subroutine solver_evaluate

  !> A neighbour list for the current positions and the derived fields: what a
  !> pair sum outside the time step (filter, vorticity) needs.
  subroutine prepare_pair_sums(s, ierr, errmsg)
    type(solver_t), intent(inout) :: s
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    call prepare_neighbours(s%cfg, s%st, s%wk, .false., ierr, errmsg)
    if (ierr /= err_ok) return
    call derived_fields(s%st, s%wk%ac)
  end subroutine prepare_pair_sums

  subroutine note_error(s)
    type(solver_t), intent(inout) :: s
    s%st%err_time = s%st%time
    s%st%err_step = s%st%itime
  end subroutine note_error
end module sph_solver

!> The Python API (f90wrap wraps it, with sph_api_data): solver instances
!> addressed by integer handles (the table is sph_handles) and flat routines of
!> plain arguments on them; this module has the life cycle, the time loop and
!> the prescribed motion, sph_api_data the configuration, fields and
!> utilities. Every routine that can fail ends with (ierr, errmsg); ierr codes
!> are in sph_kinds. The f90wrap wrapper turns a non-zero ierr into
!> RuntimeError(errmsg); instability messages start with "numerical
!> instability:" and leave the time, step and particle in the status.
module sph_api
  use sph_kinds, only: wp, err_ok, err_setup
  use sph_step, only: place_boundaries
  use sph_solver, only: solver_allocate, solver_initialise, solver_advance, solver_filter, &
       solver_vorticity, solver_evaluate, solver_request_stop
  use sph_moving, only: paddle_none, paddle_piston, paddle_flap, paddle_table
  use sph_handles, only: table, valid_handle, ready, handle_create, handle_destroy
  !$ use omp_lib, only: omp_set_num_threads, omp_get_max_threads
  implicit none
  private

  public :: api_create, api_destroy, api_allocate, api_initialise, advance, density_filter
  public :: evaluate_rates, set_num_threads, get_num_threads, request_stop
  public :: set_paddle, set_paddle_table, set_gate, place_boundaries_at, compute_vorticity

contains

  !> A new solver instance; `handle` addresses it in every other call.
  subroutine api_create(handle)
    integer, intent(out) :: handle
    call handle_create(handle)
  end subroutine api_create

  !> Free the instance `handle` (its memory is released).
  subroutine api_destroy(handle)
    integer, intent(in) :: handle
    call handle_destroy(handle)
  end subroutine api_destroy

  !> Allocate the particle arrays for np particles (nb boundary, of which
  !> nbf fixed and nbfm-nbf forced moving). Fill the fields with set_field,
  !> then call api_initialise.
  subroutine api_allocate(handle, np, nb, nbf, nbfm, ierr, errmsg)
    integer, intent(in) :: handle, np, nb, nbf, nbfm
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    if (.not. valid_handle(handle, ierr, errmsg)) return
    call solver_allocate(table(handle)%s, np, nb, nbf, nbfm, ierr, errmsg)
  end subroutine api_allocate

  !> Validate the configuration, derive the constants, complete the state (SPHysics ini).
  subroutine api_initialise(handle, ierr, errmsg)
    integer, intent(in) :: handle
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    if (.not. valid_handle(handle, ierr, errmsg)) return
    call solver_initialise(table(handle)%s, ierr, errmsg)
  end subroutine api_initialise

  !> Take steps while time < t_end, at most max_steps of them (the time loop
  !> runs in Fortran); nsteps returns the steps taken.
  subroutine advance(handle, t_end, max_steps, nsteps, ierr, errmsg)
    integer, intent(in) :: handle
    real(wp), intent(in) :: t_end
    integer, intent(in) :: max_steps
    integer, intent(out) :: nsteps
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    nsteps = 0
    if (.not. ready(handle, ierr, errmsg)) return
    call solver_advance(table(handle)%s, t_end, max_steps, nsteps, ierr, errmsg)
  end subroutine advance

  !> Ask a running `advance` of instance `handle` (in another thread) to return
  !> before its next step (flag = 1), or clear that request (flag = 0). Safe to
  !> call while `advance` runs: the flag is written and read atomically.
  subroutine request_stop(handle, flag, ierr, errmsg)
    integer, intent(in) :: handle, flag
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    if (.not. valid_handle(handle, ierr, errmsg)) return
    call solver_request_stop(table(handle)%s, flag)
  end subroutine request_stop

  !> Apply the configured density filter (Shepard, seed Eq. 13, or MLS) once, now.
  subroutine density_filter(handle, ierr, errmsg)
    integer, intent(in) :: handle
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    if (.not. ready(handle, ierr, errmsg)) return
    call solver_filter(table(handle)%s, ierr, errmsg)
  end subroutine density_filter

  !> Configure the wavemaker paddle (particles first..last, original 1-based):
  !> paddle_type 1 piston (amplitude(n), period(n), twinitial(n), n = 1..nfreq),
  !> 2 piston-flap (stroke, period(1), paddle_swl, flap_length), 3 piston
  !> from a table (set_paddle_table). See sph_moving for the formulas.
  subroutine set_paddle(handle, paddle_type, first, last, paddle_swl, flap_length, stroke, nfreq, amplitude, &
       period, twinitial, ierr, errmsg)
    integer, intent(in) :: handle, paddle_type, first, last
    real(wp), intent(in) :: paddle_swl, flap_length, stroke
    integer, intent(in) :: nfreq
    real(wp), intent(in) :: amplitude(nfreq), period(nfreq), twinitial(nfreq)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    if (.not. valid_handle(handle, ierr, errmsg)) return
    ierr = err_setup
    if (.not. any(paddle_type == [paddle_none, paddle_piston, paddle_flap, paddle_table])) then
       write (errmsg, '(a,i0)') 'unknown paddle type ', paddle_type
    else if (paddle_type /= paddle_none .and. (first < 1 .or. last < first .or. last > table(handle)%s%st%nb)) then
       write (errmsg, '(a,i0,a,i0,a,i0,a)') 'paddle particles ', first, '..', last, &
            ' are not boundary particles 1..', table(handle)%s%st%nb, ''
    else if (paddle_type /= paddle_table .and. paddle_type /= paddle_none .and. nfreq < 1) then
       errmsg = 'a piston or flap paddle needs at least one frequency'
    else if (paddle_type /= paddle_table .and. paddle_type /= paddle_none .and. any(.not. (period > 0.0_wp))) then
       errmsg = 'paddle periods must be positive'
    else if (paddle_type == paddle_flap .and. .not. (paddle_swl + flap_length > 0.0_wp)) then
       errmsg = 'flap paddle: paddle_SWL + flap_length must be positive'
    else
       ierr = err_ok
    end if
    if (ierr /= err_ok) return
    associate (motion => table(handle)%s%mo)
    motion%paddle_type = paddle_type
    motion%paddle_first = first
    motion%paddle_last = last
    motion%paddle_swl = paddle_swl
    motion%flap_length = flap_length
    motion%stroke = stroke
    motion%nfreq = nfreq
    if (allocated(motion%amplitude)) deallocate (motion%amplitude, motion%period, motion%twinitial)
    allocate (motion%amplitude(nfreq), source=amplitude)
    allocate (motion%period(nfreq), source=period)
    allocate (motion%twinitial(nfreq), source=twinitial)
    end associate
  end subroutine set_paddle

  !> The (time, x, u) table of a type-3 paddle, n rows in file order (their
  !> times need not increase: sph_moving::table_motion looks t up as SPHysics does).
  subroutine set_paddle_table(handle, n, t, x, u, ierr, errmsg)
    integer, intent(in) :: handle, n
    real(wp), intent(in) :: t(n), x(n), u(n)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    if (.not. valid_handle(handle, ierr, errmsg)) return
    ierr = err_setup
    if (n < 2) then
       errmsg = 'the paddle motion table needs at least two rows'
    else if (.not. all(abs(t) < huge(1.0_wp) .and. abs(x) < huge(1.0_wp) .and. abs(u) < huge(1.0_wp))) then
       errmsg = 'the paddle motion table holds a value that is not a finite number'
    else
       ierr = err_ok
    end if
    if (ierr /= err_ok) return
    associate (motion => table(handle)%s%mo)
    if (allocated(motion%table_t)) deallocate (motion%table_t, motion%table_x, motion%table_u)
    allocate (motion%table_t(n), source=t)
    allocate (motion%table_x(n), source=x)
    allocate (motion%table_u(n), source=u)
    end associate
  end subroutine set_paddle_table

  !> Configure a gate: particles first..last move at (vx, vz) from time t0,
  !> rising no higher than zmax.
  subroutine set_gate(handle, first, last, vx, vz, t0, zmax, ierr, errmsg)
    integer, intent(in) :: handle, first, last
    real(wp), intent(in) :: vx, vz, t0, zmax
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    if (.not. valid_handle(handle, ierr, errmsg)) return
    if (first < 1 .or. last < first .or. last > table(handle)%s%st%nb) then
       ierr = err_setup
       write (errmsg, '(a,i0,a,i0,a,i0)') 'gate particles ', first, '..', last, &
            ' are not boundary particles 1..', table(handle)%s%st%nb
       return
    end if
    associate (motion => table(handle)%s%mo)
    motion%gate_first = first
    motion%gate_last = last
    motion%gate_vx = vx
    motion%gate_vz = vz
    motion%gate_t0 = t0
    motion%gate_zmax = zmax
    end associate
  end subroutine set_gate

  !> Place the prescribed boundaries where they are at time t (for tests and
  !> for restarting); does not change the simulated time.
  subroutine place_boundaries_at(handle, t, ierr, errmsg)
    integer, intent(in) :: handle
    real(wp), intent(in) :: t
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    if (.not. ready(handle, ierr, errmsg)) return
    associate (s => table(handle)%s)
      call place_boundaries(s%cfg, s%st, s%mo, t)
    end associate
  end subroutine place_boundaries_at

  !> Velocity gradients (dudx, dudz, dwdx, dwdz) and vorticity (vort, seed
  !> Eq. 14) at the current state.
  subroutine compute_vorticity(handle, ierr, errmsg)
    integer, intent(in) :: handle
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    if (.not. ready(handle, ierr, errmsg)) return
    call solver_vorticity(table(handle)%s, ierr, errmsg)
  end subroutine compute_vorticity

  !> Evaluate the rates (dudt, dwdt, drhodt, dtedt, xcor, zcor; dt1, dt2,
  !> dt_new) at the current state without stepping.
  subroutine evaluate_rates(handle, ierr, errmsg)
    integer, intent(in) :: handle
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    if (.not. ready(handle, ierr, errmsg)) return
    call solver_evaluate(table(handle)%s, ierr, errmsg)
  end subroutine evaluate_rates


  !> Set the number of OpenMP threads (no effect without OpenMP).
  subroutine set_num_threads(n)
    integer, intent(in) :: n
    !$ call omp_set_num_threads(max(n, 1))
  end subroutine set_num_threads

  !> The number of OpenMP threads a parallel region will use (1 without OpenMP).
  subroutine get_num_threads(n)
    integer, intent(out) :: n
    n = 1
    !$ n = omp_get_max_threads()
  end subroutine get_num_threads

end module sph_api

!> The Python API (f90wrap wraps it, with sph_api_data): solver instances
!> addressed by integer handles (the table is sph_handles) and flat routines of
!> plain arguments on them; this module has the life cycle, the time loop and
!> the prescribed motion, sph_api_data the configuration, fields and
!> utilities. Every routine that can fail ends with (ierr, errmsg); ierr codes
!> are in sph_kinds. The f90wrap wrapper turns a non-zero ierr into
!> RuntimeError("ierr=<code>: " // errmsg) (fortran/run_f90wrap.py), and
!> Python picks the exception class by the code (errors.FORTRAN_ERRORS);
!> instability messages start with "numerical instability:" and leave the
!> time, step and particle in the status.
module sph_api
  use sph_kinds, only: wp, err_ok, err_setup
  use sph_step, only: place_boundaries
  use sph_solver, only: solver_allocate, solver_initialise, solver_advance, solver_filter, &
       solver_vorticity, solver_evaluate, solver_request_stop
  use sph_solver, only: solver_flush_filter
  use sph_moving, only: paddle_none, paddle_piston, paddle_flap, paddle_table
  use sph_handles, only: table, valid_handle, ready, handle_create, handle_destroy
  use sph_floating, only: bodies_allocate, bodies_initialise, bodies_set_angles
  use sph_types, only: kind_floating
  use sph_build, only: fpe_traps
  use sph_decomp, only: decomp_attach, decomp_gather, decomp_stats, decomp_nstat
  use sph_comm, only: comm_has_mpi, comm_library_version
  use, intrinsic :: ieee_exceptions, only: ieee_get_halting_mode, ieee_set_halting_mode, ieee_usual
  !$ use omp_lib, only: omp_set_num_threads, omp_get_max_threads
  implicit none
  private

  public :: api_create, api_destroy, api_allocate, api_initialise, advance, density_filter
  public :: evaluate_rates, set_num_threads, get_num_threads, request_stop
  public :: set_paddle, set_paddle_table, set_gate, place_boundaries_at, compute_vorticity
  public :: set_floating_bodies, get_floating_bodies, set_floating_angles
  public :: apply_pending_filter, set_wedge
  public :: set_decomposition, gather_state, get_decomposition, mpi_info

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
    logical :: halting(3)
    errmsg = ''
    if (.not. valid_handle(handle, ierr, errmsg)) return
    call ieee_get_halting_mode(ieee_usual, halting)
    if (fpe_traps) call ieee_set_halting_mode(ieee_usual, .true.)  ! checked build only
    call solver_initialise(table(handle)%s, ierr, errmsg)
    call ieee_set_halting_mode(ieee_usual, halting)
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
    logical :: halting(3)
    errmsg = ''
    nsteps = 0
    if (.not. ready(handle, ierr, errmsg)) return
    call ieee_get_halting_mode(ieee_usual, halting)
    if (fpe_traps) call ieee_set_halting_mode(ieee_usual, .true.)  ! checked build only
    call solver_advance(table(handle)%s, t_end, max_steps, nsteps, ierr, errmsg)
    call ieee_set_halting_mode(ieee_usual, halting)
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

  !> Configure the Raichlen sliding wedge (docs/spec/motion.md §wedge): particles
  !> first..last (original 1-based) slide down the slope `slope` (= tan beta) by
  !> the displacement x(t) of the table (t(k), x(k) [m]), n rows, t increasing.
  subroutine set_wedge(handle, first, last, slope, n, t, x, ierr, errmsg)
    integer, intent(in) :: handle, first, last
    real(wp), intent(in) :: slope
    integer, intent(in) :: n
    real(wp), intent(in) :: t(n), x(n)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    if (.not. valid_handle(handle, ierr, errmsg)) return
    ierr = err_setup
    if (first < 1 .or. last < first .or. last > table(handle)%s%st%nb) then
       write (errmsg, '(a,i0,a,i0,a,i0)') 'wedge particles ', first, '..', last, &
            ' are not boundary particles 1..', table(handle)%s%st%nb
    else if (n < 2) then
       errmsg = 'the wedge motion table needs at least two rows'
    else if (any(t(2:n) <= t(1:n - 1))) then
       errmsg = 'the wedge motion table times must increase strictly'
    else
       ierr = err_ok
    end if
    if (ierr /= err_ok) return
    associate (motion => table(handle)%s%mo)
    motion%wedge_first = first
    motion%wedge_last = last
    motion%wedge_slope = slope
    if (allocated(motion%wedge_t)) deallocate (motion%wedge_t, motion%wedge_x)
    allocate (motion%wedge_t(n), source=t)
    allocate (motion%wedge_x(n), source=x)
    end associate
  end subroutine set_wedge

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


  !> Floating bodies (docs/spec/bodies.md §bodies, Floating_Bodies.txt docs/spec/formats.md §objects), after
  !> api_initialise: body k owns the boundary particles last(k-1)+1 .. last(k)
  !> (last(0) = nbfm, last(n) = nb); mass [kg/m], inertia [kg m], friction
  !> coefficient, centre (xc, zc), velocity (u, w) and spin om as in the file:
  !> anticlockwise-positive (the generator's sign) except under i_compat = 1,
  !> where it is the original solver's clockwise-positive value.
  subroutine set_floating_bodies(handle, n, last, mass, inertia, friction, xc, zc, u, w, om, ierr, errmsg)
    integer, intent(in) :: handle, n
    integer, intent(in) :: last(n)
    real(wp), intent(in) :: mass(n), inertia(n), friction(n), xc(n), zc(n), u(n), w(n), om(n)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    integer :: k, first, id
    errmsg = ''
    if (.not. ready(handle, ierr, errmsg)) return
    associate (s => table(handle)%s)
      first = s%st%nbfm + 1
      do k = 1, n
         if (last(k) < first .or. last(k) > s%st%nb .or. (k == n .and. last(k) /= s%st%nb)) then
            ierr = err_setup
            write (errmsg, '(a,i0,a,i0,a,i0,a,i0,a)') 'floating body ', k, ' ends at particle ', last(k), &
                 ': the bodies must fill the particles nbfm+1..nb = ', s%st%nbfm + 1, '..', s%st%nb, &
                 ' in increasing blocks'
            return
         end if
         if (.not. (mass(k) > 0.0_wp .and. inertia(k) > 0.0_wp)) then
            ierr = err_setup
            write (errmsg, '(a,i0,a)') 'floating body ', k, ' needs a positive mass and moment of inertia'
            return
         end if
         first = last(k) + 1
      end do
      if (n == 0 .and. s%st%nb > s%st%nbfm) then
         ierr = err_setup
         errmsg = 'floating particles nbfm+1..nb need their bodies'
         return
      end if
      call bodies_allocate(s%st, n)
      first = s%st%nbfm + 1
      do k = 1, n
         s%st%fb%first(k) = first
         s%st%fb%last(k) = last(k)
         first = last(k) + 1
         do id = s%st%fb%first(k), s%st%fb%last(k)
            if (s%st%kind(s%st%slot(id)) /= kind_floating) then
               ierr = err_setup
               errmsg = 'a floating body holds a particle that is not a floating-body particle'
               return
            end if
         end do
      end do
      s%st%fb%mass = mass; s%st%fb%inertia = inertia; s%st%fb%friction = friction
      s%st%fb%xc = xc; s%st%fb%zc = zc; s%st%fb%u = u; s%st%fb%w = w
      s%st%fb%om = om
      if (s%cfg%i_compat == 1) s%st%fb%om = -om
      call bodies_initialise(s%cfg, s%st)
      s%wk%nl%valid = .false.
    end associate
  end subroutine set_floating_bodies

  !> The angles th [rad, anticlockwise] the n floating bodies have turned through since
  !> t = 0, after `set_floating_bodies` with a restart's particles and centres (an
  !> SPHysics restart, docs/spec/bodies.md §body-restart): the rigid offsets of their
  !> particles become R(-th) of the current arms.
  subroutine set_floating_angles(handle, n, th, ierr, errmsg)
    integer, intent(in) :: handle, n
    real(wp), intent(in) :: th(n)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    if (.not. ready(handle, ierr, errmsg)) return
    associate (st => table(handle)%s%st)
      if (n /= st%fb%n) then
         ierr = err_setup
         write (errmsg, '(a,i0,a,i0)') 'got the angles of ', n, ' floating bodies; the run has ', st%fb%n
         return
      end if
      if (n > 0) call bodies_set_angles(st, th)
    end associate
  end subroutine set_floating_angles

  !> The state of the n floating bodies: values(k, :) = xc, zc, u, w, om (in the
  !> sign of set_floating_bodies), th (angle turned since the start, anticlockwise
  !> [rad]), fx, fz, torque (the pair force and torque of the last evaluation,
  !> gravity excluded).
  subroutine get_floating_bodies(handle, n, values, ierr, errmsg)
    integer, intent(in) :: handle, n
    real(wp), intent(out) :: values(n, 9)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    values = 0.0_wp
    if (.not. ready(handle, ierr, errmsg)) return
    associate (fb => table(handle)%s%st%fb)
      if (n /= fb%n) then
         ierr = err_setup
         write (errmsg, '(a,i0,a,i0)') 'asked for ', n, ' floating bodies; the run has ', fb%n
         return
      end if
      if (n == 0) return
      values(:, 1) = fb%xc; values(:, 2) = fb%zc; values(:, 3) = fb%u; values(:, 4) = fb%w
      values(:, 5) = fb%om
      if (table(handle)%s%cfg%i_compat == 1) values(:, 5) = -fb%om
      values(:, 6) = fb%th; values(:, 7) = fb%fx; values(:, 8) = fb%fz; values(:, 9) = fb%tq
    end associate
  end subroutine get_floating_bodies
  !> Apply now the density filter that is due after the last step, if any
  !> (applied = 1), instead of at the start of the next `advance`: for outputs
  !> that SPHysics writes after the filter (DETPART, docs/spec/clocks.md §loop).
  subroutine apply_pending_filter(handle, applied, ierr, errmsg)
    integer, intent(in) :: handle
    integer, intent(out) :: applied
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    logical :: done
    errmsg = ''
    applied = 0
    if (.not. ready(handle, ierr, errmsg)) return
    call solver_flush_filter(table(handle)%s, done, ierr, errmsg)
    if (done) applied = 1
  end subroutine apply_pending_filter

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


  !> Decompose the run `handle` into slabs along x over the MPI communicator
  !> whose Fortran handle is `fcomm` (mpi4py: comm.py2f(); -1: one rank, no
  !> MPI). Collective: every rank holds the same run, initialised and with its
  !> motion set; afterwards every kernel call on it is collective (sph_decomp).
  subroutine set_decomposition(handle, fcomm, ierr, errmsg)
    integer, intent(in) :: handle, fcomm
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    if (.not. ready(handle, ierr, errmsg)) return
    associate (s => table(handle)%s)
      call decomp_attach(s%wk%dc, s%cfg, s%st, fcomm, ierr, errmsg)
      s%wk%nl%valid = .false.
    end associate
  end subroutine set_decomposition

  !> Collective: rank 0 receives every particle's state from its owner, so
  !> that its fields are those of the whole run (output); nothing when serial.
  subroutine gather_state(handle, ierr, errmsg)
    integer, intent(in) :: handle
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    if (.not. ready(handle, ierr, errmsg)) return
    if (table(handle)%s%wk%dc%active) call decomp_gather(table(handle)%s%wk%dc, table(handle)%s%st)
  end subroutine gather_state

  !> This rank's decomposition statistics (n = 15; zeros when serial): size,
  !> rank, owned particles, ghosts, halo bytes and messages sent, particles
  !> migrated in, list rebuilds, evaluations, seconds in communication, the
  !> slab [x_lo, x_hi) [m], the rebalances so far, and the collectives and the
  !> bytes of their results on this rank.
  subroutine get_decomposition(handle, n, values, ierr, errmsg)
    integer, intent(in) :: handle, n
    real(wp), intent(out) :: values(n)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    values = 0.0_wp
    if (.not. ready(handle, ierr, errmsg)) return
    if (n /= decomp_nstat) then
       ierr = err_setup
       write (errmsg, '(a,i0,a,i0)') 'get_decomposition: expected n = ', decomp_nstat, ', found ', n
       return
    end if
    call decomp_stats(table(handle)%s%wk%dc, table(handle)%s%st, values)
  end subroutine get_decomposition

  !> has_mpi = 1 when the kernel was built with MPI (meson -Dmpi=true), and the
  !> MPI library's version string.
  subroutine mpi_info(has_mpi, version)
    integer, intent(out) :: has_mpi
    character(len=512), intent(out) :: version
    has_mpi = merge(1, 0, comm_has_mpi)
    call comm_library_version(version)
  end subroutine mpi_info
end module sph_api

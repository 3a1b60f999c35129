!> The one module wrapped for Python (f90wrap). It owns the run's
!> configuration and state; Python reads and writes their components as
!> zero-copy numpy views and drives the run with `advance`. Every routine
!> that can fail ends with (ierr, errmsg); ierr codes are in sph_kinds. The
!> f90wrap wrapper turns a non-zero ierr into RuntimeError(errmsg);
!> instability messages start with "numerical instability:" and leave the
!> time, step and particle in state%err_time, err_step, err_particle.
module sph_api
  use sph_kinds, only: wp, err_ok, err_setup, err_capacity
  use sph_types, only: sph_config, sph_state, sph_motion
  use sph_kernel, only: kernel_params, kernel_setup, kernel_eval, kernel_is_valid
  use sph_eos, only: eos_point, eos_density_from_pressure, eos_cs0, eos_morris, eos_ideal_gas
  use sph_step, only: sph_work, evaluate, time_step, build_cells, place_boundaries
  use sph_ini, only: state_allocate, state_initialise
  use sph_limits, only: check_stability
  use sph_energy, only: energy_sums
  use sph_density_filter, only: filter_none, filter_shepard, filter_mls, shepard_filter, mls_filter
  use sph_gradients, only: velocity_gradients, kgc_matrices
  use sph_moving, only: paddle_none, paddle_piston, paddle_flap, paddle_table
  use sph_eos, only: eos_update
  use sph_divide, only: neighbour_cells
  use sph_ac, only: neighbour_dx
  !$ use omp_lib, only: omp_set_num_threads, omp_get_max_threads
  implicit none
  private

  type(sph_config), public, save, target :: config
  type(sph_state), public, save, target :: state
  type(sph_motion), public, save, target :: motion
  type(sph_work), save :: work
  logical, save :: ready = .false.
  logical, save :: filter_pending = .false.

  public :: api_allocate, api_initialise, advance, density_filter, evaluate_rates
  public :: energy, kernel_values, eos_values, eos_density, neighbour_pairs
  public :: set_num_threads, get_num_threads, api_reset
  public :: set_paddle, set_paddle_table, set_gate, place_boundaries_at, compute_vorticity

contains

  !> Reset the configuration to its defaults and drop the particle state.
  subroutine api_reset()
    config = sph_config()
    state = sph_state()
    motion = sph_motion()
    work = sph_work()
    ready = .false.
    filter_pending = .false.
  end subroutine api_reset

  !> Allocate the particle arrays for np particles (nb boundary, of which
  !> nbf fixed and nbfm-nbf forced moving). Fill x, z, u, w, rho, mass from
  !> Python, then call api_initialise.
  subroutine api_allocate(np, nb, nbf, nbfm, ierr, errmsg)
    integer, intent(in) :: np, nb, nbf, nbfm
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    ready = .false.
    work = sph_work()
    call state_allocate(state, np, nb, nbf, nbfm, ierr, errmsg)
  end subroutine api_allocate

  !> Validate `config`, derive the constants, complete the state (SPHysics ini).
  subroutine api_initialise(ierr, errmsg)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    call state_initialise(config, state, work, ierr, errmsg)
    ready = (ierr == err_ok)
    filter_pending = .false.
  end subroutine api_initialise

  !> Run the time loop in Fortran: take steps while time < t_end, at most
  !> max_steps of them. Applies the density filter every ndt_filter steps and
  !> checks for blow-up after every step. nsteps returns the steps taken.
  subroutine advance(t_end, max_steps, nsteps, ierr, errmsg)
    real(wp), intent(in) :: t_end
    integer, intent(in) :: max_steps
    integer, intent(out) :: nsteps
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    nsteps = 0
    if (.not. require_ready(ierr, errmsg)) return
    do while (state%time < t_end .and. nsteps < max_steps)
       ! SPHysics filters after the outputs of a step: a filter due after the last
       ! step is applied at the start of the next one, so that the outputs written
       ! between calls see the unfiltered state, as in the original.
       if (filter_pending) then
          filter_pending = .false.
          call apply_filter(ierr, errmsg)
          if (ierr /= err_ok) then
             call note_error()
             return
          end if
       end if
       call time_step(config, state, motion, work, ierr, errmsg)
       if (ierr /= err_ok) then
          call note_error()
          return
       end if
       nsteps = nsteps + 1
       if (config%i_density_filter /= filter_none) then
          filter_pending = (mod(state%itime, config%ndt_filter) == 0)
       end if
       call check_stability(config, state, ierr, errmsg)
       if (ierr /= err_ok) return
    end do
  end subroutine advance

  !> Apply the configured density filter (Shepard, seed Eq. 13, or MLS) once, now.
  subroutine density_filter(ierr, errmsg)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    if (.not. require_ready(ierr, errmsg)) return
    call apply_filter(ierr, errmsg)
  end subroutine density_filter

  !> Configure the wavemaker paddle (particles first..last, 1-based):
  !> paddle_type 1 piston (amplitude(n), period(n), twinitial(n), n = 1..nfreq),
  !> 2 piston-flap (stroke, period(1), paddle_swl, flap_length), 3 piston
  !> from a table (set_paddle_table). See sph_moving for the formulas.
  subroutine set_paddle(paddle_type, first, last, paddle_swl, flap_length, stroke, nfreq, amplitude, &
       period, twinitial, ierr, errmsg)
    integer, intent(in) :: paddle_type, first, last
    real(wp), intent(in) :: paddle_swl, flap_length, stroke
    integer, intent(in) :: nfreq
    real(wp), intent(in) :: amplitude(nfreq), period(nfreq), twinitial(nfreq)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    ierr = err_setup
    errmsg = ''
    if (.not. any(paddle_type == [paddle_none, paddle_piston, paddle_flap, paddle_table])) then
       write (errmsg, '(a,i0)') 'unknown paddle type ', paddle_type
    else if (paddle_type /= paddle_none .and. (first < 1 .or. last < first .or. last > state%nb)) then
       write (errmsg, '(a,i0,a,i0,a,i0,a)') 'paddle particles ', first, '..', last, &
            ' are not boundary particles 1..', state%nb, ''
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
  end subroutine set_paddle

  !> The (time, x, u) table of a type-3 paddle, n rows with increasing time.
  subroutine set_paddle_table(n, t, x, u, ierr, errmsg)
    integer, intent(in) :: n
    real(wp), intent(in) :: t(n), x(n), u(n)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    ierr = err_setup
    errmsg = ''
    if (n < 2) then
       errmsg = 'the paddle motion table needs at least two rows'
    else if (any(t(2:n) <= t(1:n - 1))) then
       errmsg = 'the paddle motion table times must increase strictly'
    else
       ierr = err_ok
    end if
    if (ierr /= err_ok) return
    if (allocated(motion%table_t)) deallocate (motion%table_t, motion%table_x, motion%table_u)
    allocate (motion%table_t(n), source=t)
    allocate (motion%table_x(n), source=x)
    allocate (motion%table_u(n), source=u)
  end subroutine set_paddle_table

  !> Configure a gate: particles first..last move at (vx, vz) from time t0,
  !> rising no higher than zmax.
  subroutine set_gate(first, last, vx, vz, t0, zmax, ierr, errmsg)
    integer, intent(in) :: first, last
    real(wp), intent(in) :: vx, vz, t0, zmax
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    ierr = err_ok
    errmsg = ''
    if (first < 1 .or. last < first .or. last > state%nb) then
       ierr = err_setup
       write (errmsg, '(a,i0,a,i0,a,i0)') 'gate particles ', first, '..', last, &
            ' are not boundary particles 1..', state%nb
       return
    end if
    motion%gate_first = first
    motion%gate_last = last
    motion%gate_vx = vx
    motion%gate_vz = vz
    motion%gate_t0 = t0
    motion%gate_zmax = zmax
  end subroutine set_gate

  !> Place the prescribed boundaries where they are at time t (for tests and
  !> for restarting); does not change the simulated time.
  subroutine place_boundaries_at(t, ierr, errmsg)
    real(wp), intent(in) :: t
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    if (.not. require_ready(ierr, errmsg)) return
    call place_boundaries(config, state, motion, t)
  end subroutine place_boundaries_at

  !> Velocity gradients (state%dudx, dudz, dwdx, dwdz) and vorticity
  !> (state%vort, seed Eq. 14) at the current state.
  subroutine compute_vorticity(ierr, errmsg)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    if (.not. require_ready(ierr, errmsg)) return
    call build_cells(state, work, ierr, errmsg)
    if (ierr /= err_ok) return
    if (config%i_kernel_correction == 2) call kgc_matrices(config, state, work%kp, work%cl, work%ac)
    call velocity_gradients(config, state, work%kp, work%cl, work%ac)
  end subroutine compute_vorticity

  !> The configured density filter at the current positions, then the EoS.
  subroutine apply_filter(ierr, errmsg)
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    call build_cells(state, work, ierr, errmsg)
    if (ierr /= err_ok) return
    if (allocated(work%scratch)) then
       if (size(work%scratch) < state%np) deallocate (work%scratch)
    end if
    if (.not. allocated(work%scratch)) allocate (work%scratch(state%np))
    if (config%i_density_filter == filter_mls) then
       call mls_filter(state, work%kp, work%cl, work%ac, work%scratch)
    else
       call shepard_filter(state, work%kp, work%cl, work%ac, work%scratch)
    end if
    call eos_update(config, state, 1, state%np)
  end subroutine apply_filter

  !> Evaluate the rates (state%dudt, dwdt, drhodt, dtedt, xcor, zcor, dt1,
  !> dt2, dt_new) at the current state without stepping.
  subroutine evaluate_rates(ierr, errmsg)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    if (.not. require_ready(ierr, errmsg)) return
    call evaluate(config, state, work, ierr, errmsg)
  end subroutine evaluate_rates

  !> e = [time, Ek, Ep, TE (fluid), Ek, Ep, TE (boundary)] (ENERGY row).
  subroutine energy(e)
    real(wp), intent(out) :: e(7)
    call energy_sums(config, state, e)
  end subroutine energy

  !> Kernel i_kernel with smoothing length h at n pair vectors (rx, rz):
  !> w = W, (gx, gz) = grad_i W. For tests and post-processing.
  subroutine kernel_values(i_kernel, h, n, rx, rz, w, gx, gz, ierr, errmsg)
    integer, intent(in) :: i_kernel
    real(wp), intent(in) :: h
    integer, intent(in) :: n
    real(wp), intent(in) :: rx(n), rz(n)
    real(wp), intent(out) :: w(n), gx(n), gz(n)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    type(kernel_params) :: kp
    integer :: i
    real(wp) :: rr2
    ierr = err_ok
    errmsg = ''
    w = 0.0_wp; gx = 0.0_wp; gz = 0.0_wp
    if (.not. kernel_is_valid(i_kernel) .or. .not. (h > 0.0_wp)) then
       ierr = err_setup
       write (errmsg, '(a,i0,a,es12.5)') 'invalid kernel ', i_kernel, ' or smoothing length ', h
       return
    end if
    call kernel_setup(kp, i_kernel, h)
    do i = 1, n
       rr2 = rx(i)**2 + rz(i)**2
       call kernel_eval(kp, rx(i), rz(i), rr2, w(i), gx(i), gz(i))
    end do
  end subroutine kernel_values

  !> Pressure and sound speed of the configured EoS at n densities.
  subroutine eos_values(n, rho, p, cs, ierr, errmsg)
    integer, intent(in) :: n
    real(wp), intent(in) :: rho(n)
    real(wp), intent(out) :: p(n), cs(n)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    ierr = err_ok
    errmsg = ''
    if (.not. (config%b_tait > 0.0_wp .and. config%rho0 > 0.0_wp)) then
       ierr = err_setup
       errmsg = 'EoS constants B and rho0 must be positive'
       p = 0.0_wp; cs = 0.0_wp
       return
    end if
    call eos_point(config%i_eos, rho, config%te0, config%b_tait, config%rho0, config%gamma, &
         eos_cs0(config), p, cs)
  end subroutine eos_values

  !> Density of the configured EoS at n pressures (the ideal gas at e = TE0).
  subroutine eos_density(n, p, rho)
    integer, intent(in) :: n
    real(wp), intent(in) :: p(n)
    real(wp), intent(out) :: rho(n)
    select case (config%i_eos)
    case (eos_morris)
       rho = config%rho0 + p / eos_cs0(config)**2
    case (eos_ideal_gas)
       rho = p / ((config%gamma - 1.0_wp) * config%te0)
    case default
       rho = eos_density_from_pressure(p, config%b_tait, config%rho0, config%gamma)
    end select
  end subroutine eos_density

  !> All pairs (i < j, 1-based) of active particles closer than 2h, found
  !> with the solver's cell list and sweep. npairs is the true count; if it
  !> exceeds max_pairs only the first max_pairs are stored and ierr = err_capacity.
  subroutine neighbour_pairs(max_pairs, npairs, pair_i, pair_j, ierr, errmsg)
    integer, intent(in) :: max_pairs
    integer, intent(out) :: npairs
    integer, intent(out) :: pair_i(max_pairs), pair_j(max_pairs)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    integer :: si, sj, k, c, i, j, ncells, cells(9)
    real(wp) :: four_h2, drx, drz
    errmsg = ''
    npairs = 0
    pair_i = 0; pair_j = 0
    if (.not. require_ready(ierr, errmsg)) return
    call build_cells(state, work, ierr, errmsg)
    if (ierr /= err_ok) return
    four_h2 = 4.0_wp * work%kp%h**2
    associate (cl => work%cl)
      do si = 1, cl%n
         call neighbour_cells(cl, si, cells, ncells)
         do k = 1, ncells
            c = cells(k)
            do sj = cl%cell_start(c), cl%cell_start(c + 1) - 1
               i = cl%order(si); j = cl%order(sj)
               if (j <= i) cycle
               drx = neighbour_dx(cl, cl%xs(si) - cl%xs(sj)); drz = cl%zs(si) - cl%zs(sj)
               if (drx * drx + drz * drz >= four_h2) cycle
               npairs = npairs + 1
               if (npairs <= max_pairs) then
                  pair_i(npairs) = i; pair_j(npairs) = j
               end if
            end do
         end do
      end do
    end associate
    if (npairs > max_pairs) then
       ierr = err_capacity
       write (errmsg, '(a,i0,a,i0)') 'found ', npairs, ' pairs, more than max_pairs = ', max_pairs
    end if
  end subroutine neighbour_pairs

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

  logical function require_ready(ierr, errmsg)
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    require_ready = ready
    ierr = err_ok
    if (.not. ready) then
       ierr = err_setup
       errmsg = 'the run is not initialised: call api_allocate and api_initialise first'
    end if
  end function require_ready

  subroutine note_error()
    state%err_time = state%time
    state%err_step = state%itime
  end subroutine note_error
end module sph_api

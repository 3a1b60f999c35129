!> The one module wrapped for Python (f90wrap): a table of solver instances
!> (sph_solver) addressed by integer handles, and flat routines on them. The
!> only module state of the kernel is this table. Fields are copied in and
!> out in the original (SPHysics) particle order, whatever the order of the
!> slots inside. Every routine that can fail ends with (ierr, errmsg); ierr
!> codes are in sph_kinds. The f90wrap wrapper turns a non-zero ierr into
!> RuntimeError(errmsg); instability messages start with "numerical
!> instability:" and leave the time, step and particle in the status.
module sph_api
  use sph_kinds, only: wp, err_ok, err_setup, err_capacity
  use sph_types, only: sph_config, sph_state, sph_motion
  use sph_kernel, only: kernel_params, kernel_setup, kernel_eval, kernel_is_valid
  use sph_eos, only: eos_point, eos_density_from_pressure, eos_cs0, eos_morris, eos_ideal_gas
  use sph_step, only: place_boundaries
  use sph_solver, only: solver_t, solver_allocate, solver_initialise, solver_advance, solver_filter, &
       solver_vorticity, solver_evaluate, solver_require_ready, solver_invalidate
  use sph_energy, only: energy_sums
  use sph_moving, only: paddle_none, paddle_piston, paddle_flap, paddle_table
  use sph_fields, only: real_field, int_field, config_set_int, config_set_real, config_get_int, config_get_real, &
       real_field_names, int_field_names, config_int_names, config_real_names
  use sph_divide, only: cell_grid, bin_particles
  use sph_neighbours, only: neighbour_list, build_list, list_all
  !$ use omp_lib, only: omp_set_num_threads, omp_get_max_threads
  implicit none
  private

  !> One entry of the handle table. The instance is allocated on its own, so
  !> that growing the table never moves a run that is advancing (advance
  !> releases the GIL: another Python thread may create a solver meanwhile).
  type :: solver_slot
     logical :: used = .false.
     type(solver_t), pointer :: s => null()
  end type solver_slot

  type(solver_slot), allocatable, target, save :: table(:)

  public :: api_create, api_destroy, api_allocate, api_initialise, advance, density_filter
  public :: set_config_int, set_config_real, get_config_int, get_config_real
  public :: set_field, get_field, set_int_field, get_int_field, set_boundary_pointers, get_status
  public :: evaluate_rates, energy, kernel_values, eos_values, eos_density, neighbour_pairs
  public :: set_num_threads, get_num_threads, name_count, name_of
  public :: set_paddle, set_paddle_table, set_gate, place_boundaries_at, compute_vorticity

contains

  !> A new solver instance; `handle` addresses it in every other call.
  subroutine api_create(handle)
    integer, intent(out) :: handle
    type(solver_slot), allocatable :: grown(:)
    integer :: k
    if (.not. allocated(table)) allocate (table(4))
    do k = 1, size(table)
       if (.not. table(k)%used) then
          table(k)%used = .true.
          allocate (table(k)%s)
          handle = k
          return
       end if
    end do
    allocate (grown(2 * size(table)))
    grown(1:size(table)) = table
    call move_alloc(grown, table)
    handle = size(table) / 2 + 1
    table(handle)%used = .true.
    allocate (table(handle)%s)
  end subroutine api_create

  !> Free the instance `handle` (its memory is released).
  subroutine api_destroy(handle)
    integer, intent(in) :: handle
    if (.not. allocated(table)) return
    if (handle < 1 .or. handle > size(table)) return
    if (.not. table(handle)%used) return
    deallocate (table(handle)%s)
    table(handle)%used = .false.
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

  !> Apply the configured density filter (Shepard, seed Eq. 13, or MLS) once, now.
  subroutine density_filter(handle, ierr, errmsg)
    integer, intent(in) :: handle
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    if (.not. ready(handle, ierr, errmsg)) return
    call solver_filter(table(handle)%s, ierr, errmsg)
  end subroutine density_filter

  !> Set the integer configuration component with code `code` (see name_of) (before api_initialise).
  subroutine set_config_int(handle, code, value, ierr, errmsg)
    integer, intent(in) :: handle
    integer, intent(in) :: code
    integer, intent(in) :: value
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    logical :: ok
    errmsg = ''
    if (.not. valid_handle(handle, ierr, errmsg)) return
    call config_set_int(table(handle)%s%cfg, code, value, ok)
    if (.not. ok) call unknown('integer configuration component', code, ierr, errmsg)
  end subroutine set_config_int

  !> Set the real configuration component with code `code` (see name_of) (before api_initialise).
  subroutine set_config_real(handle, code, value, ierr, errmsg)
    integer, intent(in) :: handle
    integer, intent(in) :: code
    real(wp), intent(in) :: value
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    logical :: ok
    errmsg = ''
    if (.not. valid_handle(handle, ierr, errmsg)) return
    call config_set_real(table(handle)%s%cfg, code, value, ok)
    if (.not. ok) call unknown('real configuration component', code, ierr, errmsg)
  end subroutine set_config_real

  !> The integer configuration component with code `code` (see name_of) (the Fortran default on a new instance).
  subroutine get_config_int(handle, code, value, ierr, errmsg)
    integer, intent(in) :: handle
    integer, intent(in) :: code
    integer, intent(out) :: value
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    logical :: ok
    errmsg = ''
    value = 0
    if (.not. valid_handle(handle, ierr, errmsg)) return
    call config_get_int(table(handle)%s%cfg, code, value, ok)
    if (.not. ok) call unknown('integer configuration component', code, ierr, errmsg)
  end subroutine get_config_int

  !> The real configuration component with code `code` (see name_of) (the Fortran default on a new instance).
  subroutine get_config_real(handle, code, value, ierr, errmsg)
    integer, intent(in) :: handle
    integer, intent(in) :: code
    real(wp), intent(out) :: value
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    logical :: ok
    errmsg = ''
    value = 0.0_wp
    if (.not. valid_handle(handle, ierr, errmsg)) return
    call config_get_real(table(handle)%s%cfg, code, value, ok)
    if (.not. ok) call unknown('real configuration component', code, ierr, errmsg)
  end subroutine get_config_real

  !> Set the per-particle real field with code `code` from `values` in the original order.
  !> Setting positions invalidates the neighbour list.
  subroutine set_field(handle, code, n, values, ierr, errmsg)
    integer, intent(in) :: handle
    integer, intent(in) :: code
    integer, intent(in) :: n
    real(wp), intent(in) :: values(n)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    real(wp), pointer :: f(:)
    integer :: s
    errmsg = ''
    if (.not. sized(handle, n, ierr, errmsg)) return
    associate (st => table(handle)%s%st)
      f => real_field(st, code)
      if (.not. associated(f)) then
         call unknown('particle field', code, ierr, errmsg)
         return
      end if
      do s = 1, st%np
         f(s) = values(st%id(s))
      end do
    end associate
    if (any(trim(real_field_names(code)) == ['x', 'z'])) call solver_invalidate(table(handle)%s)
  end subroutine set_field

  !> The per-particle real field with code `code` in the original order.
  subroutine get_field(handle, code, n, values, ierr, errmsg)
    integer, intent(in) :: handle
    integer, intent(in) :: code
    integer, intent(in) :: n
    real(wp), intent(out) :: values(n)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    real(wp), pointer :: f(:)
    integer :: s
    errmsg = ''
    values = 0.0_wp
    if (.not. sized(handle, n, ierr, errmsg)) return
    associate (st => table(handle)%s%st)
      f => real_field(st, code)
      if (.not. associated(f)) then
         call unknown('particle field', code, ierr, errmsg)
         return
      end if
      do s = 1, st%np
         values(st%id(s)) = f(s)
      end do
    end associate
  end subroutine get_field

  !> Set the per-particle integer field with code `code` ('iflag') in the original order.
  subroutine set_int_field(handle, code, n, values, ierr, errmsg)
    integer, intent(in) :: handle
    integer, intent(in) :: code
    integer, intent(in) :: n
    integer, intent(in) :: values(n)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    integer, pointer :: f(:)
    integer :: s
    errmsg = ''
    if (.not. sized(handle, n, ierr, errmsg)) return
    if (code < 1 .or. code > size(int_field_names)) then
       call unknown('integer particle field', code, ierr, errmsg)
       return
    end if
    if (trim(int_field_names(code)) /= 'iflag') then
       call unknown('settable integer particle field', code, ierr, errmsg)
       return
    end if
    associate (st => table(handle)%s%st)
      f => int_field(st, code)
      do s = 1, st%np
         f(s) = values(st%id(s))
      end do
    end associate
    call solver_invalidate(table(handle)%s)
  end subroutine set_int_field

  !> The per-particle integer field with code `code` (iflag, kind, id) in the original order.
  subroutine get_int_field(handle, code, n, values, ierr, errmsg)
    integer, intent(in) :: handle
    integer, intent(in) :: code
    integer, intent(in) :: n
    integer, intent(out) :: values(n)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    integer, pointer :: f(:)
    integer :: s
    errmsg = ''
    values = 0
    if (.not. sized(handle, n, ierr, errmsg)) return
    associate (st => table(handle)%s%st)
      f => int_field(st, code)
      if (.not. associated(f)) then
         call unknown('integer particle field', code, ierr, errmsg)
         return
      end if
      do s = 1, st%np
         values(st%id(s)) = f(s)
      end do
    end associate
  end subroutine get_int_field

  !> The NORMALS.init neighbour pointers (original indices) of the nb boundary particles.
  subroutine set_boundary_pointers(handle, nb, i_minus, i_plus, ierr, errmsg)
    integer, intent(in) :: handle, nb
    integer, intent(in) :: i_minus(nb), i_plus(nb)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    if (.not. valid_handle(handle, ierr, errmsg)) return
    associate (st => table(handle)%s%st)
      if (nb /= st%nb .or. .not. allocated(st%bp_minus)) then
         ierr = err_setup
         write (errmsg, '(a,i0,a,i0,a)') 'NORMALS.init has ', nb, ' rows for ', st%nb, ' boundary particles'
         return
      end if
      st%bp_minus = i_minus
      st%bp_plus = i_plus
    end associate
  end subroutine set_boundary_pointers

  !> Scalars of the state: r = [time, dt, dt1, dt2, dt_new, visc_dt, err_time, cs0],
  !> i = [itime, nlost, np, nb, err_step, err_particle, list builds, reorders].
  subroutine get_status(handle, r, i, ierr, errmsg)
    integer, intent(in) :: handle
    real(wp), intent(out) :: r(8)
    integer, intent(out) :: i(8)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    r = 0.0_wp; i = 0
    if (.not. valid_handle(handle, ierr, errmsg)) return
    associate (s => table(handle)%s)
      r = [s%st%time, s%st%dt, s%st%dt1, s%st%dt2, s%st%dt_new, s%st%visc_dt, s%st%err_time, s%st%cs0]
      i = [s%st%itime, s%st%nlost, s%st%np, s%st%nb, s%st%err_step, s%st%err_particle, s%wk%nl%builds, &
           s%wk%reorders]
    end associate
  end subroutine get_status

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

  !> The (time, x, u) table of a type-3 paddle, n rows with increasing time.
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
    else if (any(t(2:n) <= t(1:n - 1))) then
       errmsg = 'the paddle motion table times must increase strictly'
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

  !> e = [time, Ek, Ep, TE (fluid), Ek, Ep, TE (boundary)] (ENERGY row).
  subroutine energy(handle, e, ierr, errmsg)
    integer, intent(in) :: handle
    real(wp), intent(out) :: e(7)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    e = 0.0_wp
    if (.not. valid_handle(handle, ierr, errmsg)) return
    call energy_sums(table(handle)%s%cfg, table(handle)%s%st, e)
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
  subroutine eos_values(handle, n, rho, p, cs, ierr, errmsg)
    integer, intent(in) :: handle, n
    real(wp), intent(in) :: rho(n)
    real(wp), intent(out) :: p(n), cs(n)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    p = 0.0_wp; cs = 0.0_wp
    if (.not. valid_handle(handle, ierr, errmsg)) return
    associate (config => table(handle)%s%cfg)
    if (.not. (config%b_tait > 0.0_wp .and. config%rho0 > 0.0_wp)) then
       ierr = err_setup
       errmsg = 'EoS constants B and rho0 must be positive'
       p = 0.0_wp; cs = 0.0_wp
       return
    end if
    call eos_point(config%i_eos, rho, config%te0, config%b_tait, config%rho0, config%gamma, &
         eos_cs0(config), p, cs)
    end associate
  end subroutine eos_values

  !> Density of the configured EoS at n pressures (the ideal gas at e = TE0).
  subroutine eos_density(handle, n, p, rho, ierr, errmsg)
    integer, intent(in) :: handle, n
    real(wp), intent(in) :: p(n)
    real(wp), intent(out) :: rho(n)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    rho = 0.0_wp
    if (.not. valid_handle(handle, ierr, errmsg)) return
    associate (config => table(handle)%s%cfg)
    select case (config%i_eos)
    case (eos_morris)
       rho = config%rho0 + p / eos_cs0(config)**2
    case (eos_ideal_gas)
       rho = p / ((config%gamma - 1.0_wp) * config%te0)
    case default
       rho = eos_density_from_pressure(p, config%b_tait, config%rho0, config%gamma)
    end select
    end associate
  end subroutine eos_density


  !> Number of names in table t: 1 real particle fields, 2 integer particle
  !> fields, 3 integer configuration components, 4 real ones.
  subroutine name_count(t, n)
    integer, intent(in) :: t
    integer, intent(out) :: n
    select case (t)
    case (1); n = size(real_field_names)
    case (2); n = size(int_field_names)
    case (3); n = size(config_int_names)
    case (4); n = size(config_real_names)
    case default; n = 0
    end select
  end subroutine name_count

  !> The name with code `code` in table t (see name_count); blank if none.
  subroutine name_of(t, code, name)
    integer, intent(in) :: t, code
    character(len=32), intent(out) :: name
    integer :: n
    name = ''
    call name_count(t, n)
    if (code < 1 .or. code > n) return
    select case (t)
    case (1); name = real_field_names(code)
    case (2); name = int_field_names(code)
    case (3); name = config_int_names(code)
    case (4); name = config_real_names(code)
    end select
  end subroutine name_of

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

  !> All pairs (i < j, original 1-based indices) of active particles closer
  !> than 2h, found by the solver's cell grid and list builder (in the mode
  !> that lists every pair). npairs is the true count; if it exceeds
  !> max_pairs only the first max_pairs are stored and ierr = err_capacity.
  subroutine neighbour_pairs(handle, max_pairs, npairs, pair_i, pair_j, ierr, errmsg)
    integer, intent(in) :: handle
    integer, intent(in) :: max_pairs
    integer, intent(out) :: npairs
    integer, intent(out) :: pair_i(max_pairs), pair_j(max_pairs)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    type(cell_grid) :: cg
    type(neighbour_list) :: nl
    integer :: s, k, i, j
    real(wp) :: rc
    errmsg = ''
    npairs = 0
    pair_i = 0; pair_j = 0
    if (.not. ready(handle, ierr, errmsg)) return
    associate (st => table(handle)%s%st)
      rc = 2.0_wp * table(handle)%s%wk%kp%h
      call bin_particles(cg, st%x, st%z, st%iflag, rc, 0.1_wp * rc, st%xmin_container, st%x_period, &
           ierr, errmsg)
      if (ierr /= err_ok) return
      call build_list(nl, cg, st, list_all, .true., rc, 0.0_wp)
      do s = 1, st%np
         do k = nl%first(s), nl%first(s + 1) - 1
            i = st%id(s); j = st%id(nl%j(k))
            if (j <= i) cycle
            npairs = npairs + 1
            if (npairs <= max_pairs) then
               pair_i(npairs) = i; pair_j(npairs) = j
            end if
         end do
      end do
    end associate
    if (npairs > max_pairs) then
       ierr = err_capacity
       write (errmsg, '(a,i0,a,i0)') 'found ', npairs, ' pairs, more than max_pairs = ', max_pairs
    end if
  end subroutine neighbour_pairs

  logical function valid_handle(handle, ierr, errmsg) result(ok)
    integer, intent(in) :: handle
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    ierr = err_ok
    ok = allocated(table)
    if (ok) ok = handle >= 1 .and. handle <= size(table)
    if (ok) ok = table(handle)%used
    if (.not. ok) then
       ierr = err_setup
       write (errmsg, '(a,i0)') 'no solver instance with handle ', handle
    end if
  end function valid_handle

  logical function ready(handle, ierr, errmsg) result(ok)
    integer, intent(in) :: handle
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    ok = valid_handle(handle, ierr, errmsg)
    if (ok) ok = solver_require_ready(table(handle)%s, ierr, errmsg)
  end function ready

  !> A handle whose state holds n particles.
  logical function sized(handle, n, ierr, errmsg) result(ok)
    integer, intent(in) :: handle, n
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    ok = valid_handle(handle, ierr, errmsg)
    if (.not. ok) return
    ok = allocated(table(handle)%s%st%x)
    if (ok) ok = (table(handle)%s%st%np == n)
    if (.not. ok) then
       ierr = err_setup
       write (errmsg, '(a,i0,a,i0,a)') 'a field of ', n, ' values for ', table(handle)%s%st%np, &
            ' particles (allocate the particles first)'
    end if
  end function sized

  subroutine unknown(what, code, ierr, errmsg)
    character(len=*), intent(in) :: what
    integer, intent(in) :: code
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    ierr = err_setup
    write (errmsg, '(a,a,a,i0)') 'unknown ', what, ' code ', code
  end subroutine unknown
end module sph_api

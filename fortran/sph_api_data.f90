!> The data half of the Python API (f90wrap wraps it beside sph_api): the
!> configuration by component code, the particle fields in the original order,
!> the state's scalars, energy, and the kernel/EoS/neighbour utilities for tests
!> and post-processing. Codes and names come from sph_fields (name_of).
module sph_api_data
  use sph_kinds, only: wp, err_ok, err_setup, err_capacity
  use sph_kernel, only: kernel_params, kernel_setup, kernel_eval, kernel_is_valid
  use sph_eos, only: eos_point, eos_density_from_pressure, eos_cs0, eos_morris, eos_ideal_gas
  use sph_solver, only: solver_invalidate
  use sph_energy, only: energy_sums
  use sph_fields, only: real_field, int_field, config_int, config_real, &
       real_field_names, int_field_names, config_int_names, config_real_names
  use sph_divide, only: cell_grid, bin_particles
  use sph_neighbours, only: neighbour_list, build_list, list_all
  use sph_handles, only: table, valid_handle, ready, sized, unknown
  use sph_checkpoint, only: checkpoint_sizes, checkpoint_pack, checkpoint_unpack
  use sph_riemann, only: riemann_eos, hllc_solve, beta_minmod
  use sph_budget, only: n_terms, n_energies, budget_term_names, budget_energies, budget_reset
  use sph_step, only: shift_step
  implicit none
  private

  public :: set_config_int, set_config_real, get_config_int, get_config_real
  public :: set_field, get_field, set_int_field, get_int_field, set_boundary_pointers, get_status
  public :: energy, kernel_values, eos_values, eos_density, neighbour_pairs, name_count, name_of
  public :: checkpoint_size, checkpoint_get, checkpoint_put, set_restart_clock
  public :: riemann_values, limiter_values
  public :: budget_get, budget_restart, shift_once

contains

  !> Set the integer configuration component with code `code` (see name_of) (before api_initialise).
  subroutine set_config_int(handle, code, value, ierr, errmsg)
    integer, intent(in) :: handle
    integer, intent(in) :: code
    integer, intent(in) :: value
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    integer, pointer :: c
    errmsg = ''
    if (.not. valid_handle(handle, ierr, errmsg)) return
    c => config_int(table(handle)%s%cfg, code)
    if (.not. associated(c)) then
       call unknown('integer configuration component', code, ierr, errmsg)
       return
    end if
    c = value
  end subroutine set_config_int

  !> Set the real configuration component with code `code` (see name_of) (before api_initialise).
  subroutine set_config_real(handle, code, value, ierr, errmsg)
    integer, intent(in) :: handle
    integer, intent(in) :: code
    real(wp), intent(in) :: value
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    real(wp), pointer :: c
    errmsg = ''
    if (.not. valid_handle(handle, ierr, errmsg)) return
    c => config_real(table(handle)%s%cfg, code)
    if (.not. associated(c)) then
       call unknown('real configuration component', code, ierr, errmsg)
       return
    end if
    c = value
  end subroutine set_config_real

  !> The integer configuration component with code `code` (see name_of) (the Fortran default on a new instance).
  subroutine get_config_int(handle, code, value, ierr, errmsg)
    integer, intent(in) :: handle
    integer, intent(in) :: code
    integer, intent(out) :: value
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    integer, pointer :: c
    errmsg = ''
    value = 0
    if (.not. valid_handle(handle, ierr, errmsg)) return
    c => config_int(table(handle)%s%cfg, code)
    if (.not. associated(c)) then
       call unknown('integer configuration component', code, ierr, errmsg)
       return
    end if
    value = c
  end subroutine get_config_int

  !> The real configuration component with code `code` (see name_of) (the Fortran default on a new instance).
  subroutine get_config_real(handle, code, value, ierr, errmsg)
    integer, intent(in) :: handle
    integer, intent(in) :: code
    real(wp), intent(out) :: value
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    real(wp), pointer :: c
    errmsg = ''
    value = 0.0_wp
    if (.not. valid_handle(handle, ierr, errmsg)) return
    c => config_real(table(handle)%s%cfg, code)
    if (.not. associated(c)) then
       call unknown('real configuration component', code, ierr, errmsg)
       return
    end if
    value = c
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
      if (size(f) /= st%np) then
         ierr = err_setup
         errmsg = 'particle field '//trim(real_field_names(code))//' is not used by this configuration'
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
      if (size(f) /= st%np) then
         ierr = err_setup
         errmsg = 'particle field '//trim(real_field_names(code))//' is not used by this configuration'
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

  !> The energy budget (sph_budget, cfg%i_budget = 1): values(1:10) = [t0 (time of
  !> the last restart of the budget), time, steps accumulated, largest relative
  !> mismatch of the terms against the momentum and the continuity rates, Ek, Ep,
  !> Eel of the fluid, Eel of the dynamic boundary particles, Ewall (potential of the
  !> fixed repulsive walls) (now)], then the works since t0 of the terms (names:
  !> table 5 of name_of) [J/m]. n = 10 + the term count.
  subroutine budget_get(handle, n, values, ierr, errmsg)
    integer, intent(in) :: handle, n
    real(wp), intent(out) :: values(n)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    real(wp) :: e(n_energies)
    errmsg = ''
    values = 0.0_wp
    if (.not. ready(handle, ierr, errmsg)) return
    if (n /= 5 + n_energies + n_terms) then
       ierr = err_setup
       write (errmsg, '(a,i0,a,i0)') 'energy budget: asked for ', n, ' values, it has ', 5 + n_energies + n_terms
       return
    end if
    associate (s => table(handle)%s)
      call budget_energies(s%cfg, s%st, s%wk%kp%h, e)
      values(1:5 + n_energies) = [s%wk%bg%t0, s%st%time, s%wk%bg%steps, s%wk%bg%mismatch, s%wk%bg%mismatch_rho, e]
      values(6 + n_energies:) = s%wk%bg%work
    end associate
  end subroutine budget_get

  !> Zero the works of the energy budget and start it at the current time.
  subroutine budget_restart(handle, ierr, errmsg)
    integer, intent(in) :: handle
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    if (.not. ready(handle, ierr, errmsg)) return
    call budget_reset(table(handle)%s%wk%bg, table(handle)%s%st)
  end subroutine budget_restart

  !> One pass of particle shifting (sph_shift) for a step of length dt at the
  !> current state, as the time step applies it (cfg%i_shifting must be on);
  !> flag(k) of original index k: 0 bulk, 1 surface (not in use after the band
  !> pass), 2 isolated, 3 near-surface band, 0 for boundary particles. For tests.
  subroutine shift_once(handle, dt, n, flag, ierr, errmsg)
    integer, intent(in) :: handle, n
    real(wp), intent(in) :: dt
    integer, intent(out) :: flag(n)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    integer :: s
    errmsg = ''
    flag = 0
    if (.not. sized(handle, n, ierr, errmsg)) return
    if (.not. ready(handle, ierr, errmsg)) return
    associate (sv => table(handle)%s)
      if (sv%cfg%i_shifting == 0) then
         ierr = err_setup
         errmsg = 'particle shifting is off (i_shifting = 0)'
         return
      end if
      call shift_step(sv%cfg, sv%st, sv%wk, dt, ierr, errmsg)
      if (ierr /= err_ok) return
      do s = 1, sv%st%np
         flag(sv%st%id(s)) = sv%wk%sh%flag(s)
      end do
    end associate
  end subroutine shift_once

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

  !> The HLLC solver of Riemann SPH (docs/spec/riemann.md §hllc) for n pair-frame
  !> problems, for tests: left(4, n) and right(4, n) hold rho, u_n, u_t and the
  !> specific internal energy e of each side; xi(n) the sampling speeds. out(9, n):
  !> the sampled rho, u_n, u_t, e and p, then u*, p*, S_L, S_R; ok(n) = 0 where no
  !> wave region holds xi. cs0 is sqrt(gamma B / rho0) as in the solver.
  subroutine riemann_values(i_eos, b_tait, rho0, gamma, n, left, right, xi, out, ok, ierr, errmsg)
    integer, intent(in) :: i_eos
    real(wp), intent(in) :: b_tait, rho0, gamma
    integer, intent(in) :: n
    real(wp), intent(in) :: left(4, n), right(4, n), xi(n)
    real(wp), intent(out) :: out(9, n)
    integer, intent(out) :: ok(n)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    type(riemann_eos) :: re
    integer :: k
    logical :: good
    real(wp) :: enl, enr, en_a
    ierr = err_ok
    errmsg = ''
    out = 0.0_wp
    ok = 0
    re = riemann_eos(i_eos, b_tait, rho0, gamma, sqrt(gamma * b_tait / rho0))
    do k = 1, n
       enl = left(1, k) * (left(4, k) + 0.5_wp * (left(2, k)**2 + left(3, k)**2))
       enr = right(1, k) * (right(4, k) + 0.5_wp * (right(2, k)**2 + right(3, k)**2))
       call hllc_solve(re, left(1, k), left(2, k), left(3, k), enl, right(1, k), right(2, k), right(3, k), &
            enr, xi(k), out(1, k), out(2, k), out(3, k), en_a, out(5, k), out(6, k), out(7, k), out(8, k), &
            out(9, k), good)
       out(4, k) = en_a / out(1, k) - 0.5_wp * (out(2, k)**2 + out(3, k)**2)
       if (good) ok(k) = 1
    end do
  end subroutine riemann_values

  !> The beta-minmod limiter (docs/spec/riemann.md §muscl) at n slope pairs, for
  !> tests: di, dj the half-distance slopes of i and j, d = phi_j - phi_i.
  subroutine limiter_values(beta, n, di, dj, d, si, sj, ierr, errmsg)
    real(wp), intent(in) :: beta
    integer, intent(in) :: n
    real(wp), intent(in) :: di(n), dj(n), d(n)
    real(wp), intent(out) :: si(n), sj(n)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    integer :: k
    ierr = err_ok
    errmsg = ''
    do k = 1, n
       call beta_minmod(beta, di(k), dj(k), d(k), si(k), sj(k))
    end do
  end subroutine limiter_values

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
  !> fields, 3 integer configuration components, 4 real ones, 5 energy-budget terms.
  subroutine name_count(t, n)
    integer, intent(in) :: t
    integer, intent(out) :: n
    select case (t)
    case (1); n = size(real_field_names)
    case (2); n = size(int_field_names)
    case (3); n = size(config_int_names)
    case (4); n = size(config_real_names)
    case (5); n = n_terms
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
    case (5); name = budget_term_names(code)
    end select
  end subroutine name_of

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
  !> n = lengths of the two checkpoint buffers (reals, integers) of instance `handle`
  !> (sph_checkpoint).
  subroutine checkpoint_size(handle, n, ierr, errmsg)
    integer, intent(in) :: handle
    integer, intent(out) :: n(2)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    n = 0
    if (.not. ready(handle, ierr, errmsg)) return
    call checkpoint_sizes(table(handle)%s, n(1), n(2))
  end subroutine checkpoint_size

  !> The complete run state of instance `handle` (between steps) as two buffers.
  subroutine checkpoint_get(handle, nr, ni, r, iv, ierr, errmsg)
    integer, intent(in) :: handle, nr, ni
    real(wp), intent(out) :: r(nr)
    integer, intent(out) :: iv(ni)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    integer :: mr, mi
    errmsg = ''
    r = 0.0_wp; iv = 0
    if (.not. ready(handle, ierr, errmsg)) return
    call checkpoint_sizes(table(handle)%s, mr, mi)
    if (mr /= nr .or. mi /= ni) then
       ierr = err_capacity
       errmsg = 'checkpoint_get: buffer lengths differ from checkpoint_size'
       return
    end if
    call checkpoint_pack(table(handle)%s, r, iv)
  end subroutine checkpoint_get

  !> Replace the run state of instance `handle` (initialised with the same
  !> configuration and particles) by a checkpoint from checkpoint_get.
  subroutine checkpoint_put(handle, nr, ni, r, iv, ierr, errmsg)
    integer, intent(in) :: handle, nr, ni
    real(wp), intent(in) :: r(nr)
    integer, intent(in) :: iv(ni)
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    if (.not. ready(handle, ierr, errmsg)) return
    call checkpoint_unpack(table(handle)%s, r, iv, ierr, errmsg)
  end subroutine checkpoint_put

  !> Continue instance `handle` (just initialised from the restart particles) as
  !> SPHysics' restart does (docs/spec/clocks.md §legacy-restart): the clock of RESTART (time,
  !> steps taken, next time step), the Verlet previous-step values set to the current
  !> ones; the Beeman histories stay zero, e and p, c were reset by api_initialise.
  subroutine set_restart_clock(handle, time, itime, dt, ierr, errmsg)
    integer, intent(in) :: handle
    real(wp), intent(in) :: time
    integer, intent(in) :: itime
    real(wp), intent(in) :: dt
    integer, intent(out) :: ierr
    character(len=512), intent(out) :: errmsg
    errmsg = ''
    if (.not. ready(handle, ierr, errmsg)) return
    if (itime < 0 .or. .not. (dt > 0.0_wp) .or. .not. (time >= 0.0_wp)) then
       ierr = err_setup
       write (errmsg, '(a,es14.6,a,i0,a,es14.6)') 'restart clock: time ', time, ', itime ', itime, &
            ', dt ', dt
       return
    end if
    associate (st => table(handle)%s%st)
      st%time = time
      st%itime = itime
      st%dt = dt
      st%um = st%u
      st%wm = st%w
      st%rhom = st%rho
    end associate
  end subroutine set_restart_clock

end module sph_api_data

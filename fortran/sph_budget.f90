!> Energy budget (issue 16 item 1; wave_damping.md docs/spec/formats.md §inputs "per-term power budget"):
!> the work of every term of the momentum and continuity equations, summed over
!> the steps, against the change of E = kinetic + potential + elastic energy.
!>
!> A diagnostic, off by default (cfg%i_budget = 0: nothing here runs). When on,
!> sph_step calls `budget_accumulate` once per step, inside the evaluation at
!> the half step (t^n + dt/2) of the predictor-corrector or symplectic step,
!> after the pair sums and before the SPS stress is renewed, so that it sees
!> exactly the state and the (lagged) stresses that the rates of the step were
!> computed from. It evaluates each term's acceleration of every fluid particle
!> in its own loop over the neighbour list (sph_neighbours::load_chunk; the hot
!> loops of sph_ac are not touched) with the pair arithmetic of sph_ac (seed
!> Eq. 4-6, 10, Lo & Shao laminar viscosity, Monaghan tensile term) and of
!> sph_boundary::repulsive_force (docs/spec/numerics.md §repulsive), and checks that
!> the terms add up to the rates of sph_ac (`mismatch`).
!>
!> Why the accounting is exact per step: both integrators end the step with
!> v^{n+1} = v^n + dt a^{n+1/2}, so the kinetic energy changes by exactly
!> sum_i m_i dt a_i . vbar_i, vbar = (v^n + v^{n+1})/2 = v^n + dt/2 a^{n+1/2},
!> and a = sum_k a_k - g e_z splits it into the term works W_k = dt sum_i m_i
!> a_k,i . vbar_i. The potential energy changes by m g dz: PC moves z by
!> dt (w^{n+1/2} + zcor), so besides the gravity work (-m g dt wbar) it gains
!> m g dt zcor (XSPH, seed Eq. 7) and m g dt (w^{n+1/2} - wbar) (the PC's
!> position update, "integrator"); the symplectic step moves z by dt wbar (both
!> zero). The elastic energy e(rho) = int p/rho^2 drho changes by p/rho^2 drho
!> to O(dt^2) per step: "compression" W = dt sum m p/rho^2 drho/dt at the half
!> step. What is not a term (O(dt^2) of the elastic energy, lost particles,
!> floating bodies) is the residual dE - sum W.
!>
!> The density filter's jump (the change of the elastic energy when the filter
!> replaces rho) and the dynamic boundary's clamp at rho0 are added by
!> `budget_filter_jump` and in `budget_accumulate`.
module sph_budget
  use sph_kinds, only: wp
  use sph_types, only: sph_config, sph_state, kind_fluid, kind_fixed
  use sph_kernel, only: kernel_params
  use sph_neighbours, only: neighbour_list, chunk, jk, load_chunk, min_image
  use sph_boundary, only: bc_repulsive, bc_dynamic, repulsive_force
  use sph_divide, only: ensure_real
  use sph_ac_modern, only: modern_params, modern_setup, modern_pairs
  implicit none
  private

  !> The terms, in code order (their names: budget_term_names).
  integer, parameter, public :: bt_pressure = 1          !< pressure, fluid-fluid pairs (seed Eq. 5)
  integer, parameter, public :: bt_pressure_wall = 2     !< pressure from fixed boundary particles (DBC)
  integer, parameter, public :: bt_pressure_moving = 3   !< ... from moving/floating boundary particles (DBC)
  integer, parameter, public :: bt_compression = 4       !< fluid elastic energy, fluid-fluid continuity (Eq. 4)
  integer, parameter, public :: bt_compression_wall = 5  !< fluid elastic energy, continuity over boundary pairs
  integer, parameter, public :: bt_compression_bound = 6 !< elastic energy of the DBC particles
  integer, parameter, public :: bt_tensile = 7           !< tensile correction (Monaghan 2000)
  integer, parameter, public :: bt_artificial = 8        !< artificial viscosity, fluid-fluid (Eq. 6)
  integer, parameter, public :: bt_laminar = 9           !< laminar viscosity, fluid-fluid (Lo & Shao)
  integer, parameter, public :: bt_sps = 10              !< SPS stress, fluid-fluid (Eq. 10)
  integer, parameter, public :: bt_wall_friction = 11    !< DBC: viscosity (AV/laminar/SPS) of fixed-wall pairs
  integer, parameter, public :: bt_moving_friction = 12  !< DBC: ... of moving-boundary pairs
  integer, parameter, public :: bt_wall_force = 13       !< iBC = 1: fixed walls' force at v_ij = 0, c_i = c0
  ! (docs/spec/numerics.md §repulsive)
  integer, parameter, public :: bt_wall_stiffness = 14   !< ... its change with c_i = c(rho_i) (A ~ c_i^2)
  integer, parameter, public :: bt_wall_damping = 15     !< ... its velocity-dependent rest (eps_u, separation)
  integer, parameter, public :: bt_moving_force = 16     !< iBC = 1: repulsive force of moving boundaries
  integer, parameter, public :: bt_wall_viscosity = 17   !< iBC = 1: wall viscosity of fixed walls
  integer, parameter, public :: bt_moving_viscosity = 18 !< iBC = 1: wall viscosity of moving boundaries
  integer, parameter, public :: bt_xsph = 19             !< XSPH: m g zcor (PC)
  integer, parameter, public :: bt_integrator = 20       !< PC position update: m g (w^{n+1/2} - wbar)
  integer, parameter, public :: bt_filter = 21           !< density filter jumps (Shepard, Eq. 13, or MLS)
  integer, parameter, public :: bt_clamp = 22            !< DBC density clamp at rho0
  integer, parameter, public :: bt_shift = 23            !< particle shifting's jump of E (sph_shift)
  !> elastic energy from the density diffusion (sph_ac_modern): m p/rho^2 D_i
  integer, parameter, public :: bt_diffusion = 24
  integer, parameter, public :: n_terms = 24
  integer, parameter, public :: n_energies = 5           !< Ek, Ep, Eel, Eel_bound, Ewall

  character(len=20), parameter, public :: budget_term_names(n_terms) = [character(len=20) :: &
       'pressure', 'pressure_wall', 'pressure_moving', 'compression', 'compression_wall', &
       'compression_bound', 'tensile', 'artificial', 'laminar', 'sps', 'wall_friction', &
       'moving_friction', 'wall_force', 'wall_stiffness', 'wall_damping', &
       'moving_force', 'wall_viscosity', 'moving_viscosity', &
       'xsph', 'integrator', 'filter', 'clamp', 'shift', 'diffusion']

  !> Accumulated works since the last reset and the per-particle scratch.
  type, public :: budget_work
     real(wp) :: work(n_terms) = 0.0_wp  !< [J/m] since t0
     real(wp) :: t0 = 0.0_wp             !< time of the last reset [s]
     real(wp) :: steps = 0.0_wp          !< steps accumulated
     real(wp) :: mismatch = 0.0_wp       !< max over steps of max|sum_k a_k - g - a| / max|a|
     real(wp) :: mismatch_rho = 0.0_wp   !< the same for drho/dt
     real(wp), allocatable :: pp(:, :)   !< (n_terms, np) per-particle powers of one step
  end type budget_work

  public :: budget_accumulate, budget_filter_jump, budget_energies, budget_reset, elastic_energy
  public :: budget_supported

contains

  !> Whether the budget can be computed for cfg: '' or the reason why not.
  pure function budget_supported(cfg) result(why)
    type(sph_config), intent(in) :: cfg
    character(len=120) :: why
    why = ''
    if (cfg%i_budget == 0) return
    if (cfg%i_budget /= 1) then
       why = 'the energy budget option i_budget must be 0 (off) or 1 (on)'
    else if (cfg%i_algorithm /= 1 .and. cfg%i_algorithm /= 3) then
       why = 'the energy budget needs the predictor-corrector or symplectic integrator'
    else if (cfg%i_riemann /= 0) then
       why = 'the energy budget is not available with the Riemann solvers'
    else if (cfg%i_eos /= 1 .and. cfg%i_eos /= 3) then
       why = 'the energy budget needs the Tait or Morris equation of state'
    end if
  end function budget_supported

  !> Elastic (internal) energy per unit mass e(rho) = int_rho0^rho p/rho'^2 drho'
  !> of the barotropic EoS (docs/spec/numerics.md §eos): Tait (seed Eq. 8)
  !> e = B/rho0 [((rho/rho0)^(gamma-1) - 1)/(gamma-1) - (1 - rho0/rho)], Morris
  !> e = c0^2 [ln(rho/rho0) - (1 - rho0/rho)]; written with expm1/log1p so that
  !> the O(delta^2) value keeps its digits (delta = rho/rho0 - 1 ~ 1e-2).
  elemental real(wp) function elastic_energy(i_eos, rho, b, rho0, gamma, cs0) result(e)
    integer, intent(in) :: i_eos
    real(wp), intent(in) :: rho, b, rho0, gamma, cs0
    real(wp) :: d, l1
    d = rho / rho0 - 1.0_wp
    l1 = log1p_(d)
    if (i_eos == 3) then
       e = cs0 * cs0 * (l1 - d / (1.0_wp + d))
    else
       e = b / rho0 * (expm1_((gamma - 1.0_wp) * l1) / (gamma - 1.0_wp) - d / (1.0_wp + d))
    end if
  end function elastic_energy

  elemental real(wp) function log1p_(x) result(y)
    real(wp), intent(in) :: x
    real(wp) :: u
    u = 1.0_wp + x
    if (u == 1.0_wp) then
       y = x
    else
       y = log(u) * x / (u - 1.0_wp)       ! Goldberg's trick: exact to rounding
    end if
  end function log1p_

  elemental real(wp) function expm1_(x) result(y)
    real(wp), intent(in) :: x
    real(wp) :: u
    u = exp(x)
    if (u == 1.0_wp) then
       y = x
    else if (u - 1.0_wp == -1.0_wp) then
       y = -1.0_wp
    else
       y = (u - 1.0_wp) * x / log(u)       ! Kahan's trick
    end if
  end function expm1_

  !> Zero the works; t0 = the current time.
  subroutine budget_reset(bg, st)
    type(budget_work), intent(inout) :: bg
    type(sph_state), intent(in) :: st
    bg%work = 0.0_wp
    bg%t0 = st%time
    bg%steps = 0.0_wp
    bg%mismatch = 0.0_wp
    bg%mismatch_rho = 0.0_wp
  end subroutine budget_reset

  !> e = [Ek, Ep, Eel] of the active fluid, Eel of the dynamic boundary particles and
  !> Ewall, the potential of the fixed repulsive walls (`wall_potential`) [J/m].
  subroutine budget_energies(cfg, st, h, e)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(in) :: st
    real(wp), intent(in) :: h
    real(wp), intent(out) :: e(n_energies)
    integer :: i
    e = 0.0_wp
    do i = 1, st%np
       if (st%kind(i) == kind_fluid) then
          if (st%iflag(i) == 0) cycle
          e(1) = e(1) + 0.5_wp * st%mass(i) * (st%u(i)**2 + st%w(i)**2)
          e(2) = e(2) + cfg%g * st%mass(i) * st%z(i)
          e(3) = e(3) + st%mass(i) * elastic_energy(cfg%i_eos, st%rho(i), cfg%b_tait, cfg%rho0, cfg%gamma, st%cs0)
       else if (cfg%ibc == bc_dynamic) then
          e(4) = e(4) + st%mass(i) * elastic_energy(cfg%i_eos, st%rho(i), cfg%b_tait, cfg%rho0, cfg%gamma, st%cs0)
       end if
    end do
    if (cfg%ibc == bc_repulsive) e(5) = wall_potential(cfg, st, h)
  end subroutine budget_energies

  !> Potential of the fixed repulsive walls: the force of sph_boundary::repulsive_force
  !> at v_ij = 0 with c_i = c0 (bt_wall_force), f = F(xi) (1 - q)/sqrt(q) n with q = psi/2h,
  !> integrated along the normal from psi to 2h: phi = m_i F 2h (4/3 - 2 sqrt(q) + 2/3
  !> q^(3/2)), F = f sqrt(q)/(1 - q). Exact for a straight wall, where the tangential
  !> weights 1/2 (1 + cos(pi xi/db)) of a row of particles at spacing db sum to one;
  !> eps_z depends on z_i only across z = h_SWL (the side walls). sph_ac applies the
  !> force to pairs closer than 2h only, so the potential jumps where a particle
  !> crosses r = 2h with psi < 2h: W(wall_force) + dEwall is that non-conservation.
  !> Ewall is not part of E (the wall force's work is a term); it tells how much of
  !> that work is stored. Every fluid particle against every fixed boundary particle:
  !> for readings, not for the time loop.
  real(wp) function wall_potential(cfg, st, h) result(phi)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(in) :: st
    real(wp), intent(in) :: h
    integer :: i, b, jb
    real(wp) :: lx, half_lx, ddx, ddz, psi, q, fx, fz, sq
    lx = st%x_period
    half_lx = huge(1.0_wp)
    if (lx > 0.0_wp) half_lx = 0.5_wp * lx
    phi = 0.0_wp
    do b = 1, st%np
       if (st%kind(b) /= kind_fixed) cycle
       jb = st%id(b)
       do i = 1, st%np
          if (st%kind(i) /= kind_fluid .or. st%iflag(i) == 0) cycle
          ddz = st%z(i) - st%z(b)
          if (abs(ddz) >= 2.0_wp * h) cycle
          ddx = min_image(st%x(i) - st%x(b), lx, half_lx)
          if (ddx * ddx + ddz * ddz >= 4.0_wp * h * h) cycle   ! wall_pairs: pairs inside 2h only
          psi = ddx * st%bnx(jb) + ddz * st%bnz(jb)
          q = psi / (2.0_wp * h)
          if (.not. (q > 0.0_wp .and. q < 1.0_wp)) cycle
          call repulsive_force(cfg, st%cs0, h, ddx, ddz, 0.0_wp, 0.0_wp, st%cs0, st%z(i), st%bnx(jb), &
               st%bnz(jb), st%bdb_minus(jb), st%bdb_plus(jb), st%z(b), st%u(b), st%w(b), fx, fz)
          sq = sqrt(q)
          phi = phi + st%mass(i) * sqrt(fx * fx + fz * fz) * sq / (1.0_wp - q) * 2.0_wp * h &
               * (4.0_wp / 3.0_wp - 2.0_wp * sq + 2.0_wp / 3.0_wp * q * sq)
       end do
    end do
  end function wall_potential

  !> The energy before a density filter (phase 0) and after it (phase 1: the
  !> difference, the elastic energy's, is the filter's work).
  subroutine budget_filter_jump(cfg, st, h, bg, phase, before)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(in) :: st
    real(wp), intent(in) :: h
    type(budget_work), intent(inout) :: bg
    integer, intent(in) :: phase
    real(wp), intent(inout) :: before
    real(wp) :: e(n_energies)
    call budget_energies(cfg, st, h, e)
    if (phase == 0) then
       before = sum(e)
    else
       bg%work(bt_filter) = bg%work(bt_filter) + (sum(e) - before)
    end if
  end subroutine budget_filter_jump

  !> Add the works of the step being taken (see the module header). Called at
  !> the half-step evaluation, after ac_rates (st%dudt, dwdt, drhodt, zcor are
  !> the rates of the step; st%uo, wo, rhoo the state at t^n; st%dt the step)
  !> and before sps_stress. `dbc`: the boundary densities are integrated in
  !> this step. `wk_prs`, `wk_vol`, `wk_rs`, `wk_gbeta`: P/rho^2, m/rho, R and the corrected
  !> gradient's bulk weight of sph_ac's
  !> derived_fields for this state.
  subroutine budget_accumulate(cfg, st, kp, nl, wk_prs, wk_vol, wk_rs, wk_gbeta, dbc, bg)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(in) :: st
    type(kernel_params), intent(in) :: kp
    type(neighbour_list), intent(in) :: nl
    real(wp), intent(in) :: wk_prs(:), wk_vol(:), wk_rs(:), wk_gbeta(:)
    logical, intent(in) :: dbc
    type(budget_work), intent(inout) :: bg
    integer :: i, k
    real(wp) :: dt, half, amax, rmax, dmax, drmax, ax(n_terms), az(n_terms), ar(3)
    real(wp) :: ub, wb, rnew, epsr, tot(n_terms)

    dt = st%dt
    half = 0.5_wp * dt
    if (allocated(bg%pp)) then
       if (size(bg%pp, 2) /= st%np) deallocate (bg%pp)
    end if
    if (.not. allocated(bg%pp)) allocate (bg%pp(n_terms, st%np))
    amax = 0.0_wp; rmax = 0.0_wp; dmax = 0.0_wp; drmax = 0.0_wp
    !$omp parallel do schedule(dynamic, 64) private(ax, az, ar, ub, wb, rnew, epsr, k) &
    !$omp& reduction(max:amax, rmax, dmax, drmax)
    do i = 1, st%np
       bg%pp(:, i) = 0.0_wp
       if (st%iflag(i) == 0) cycle
       if (st%kind(i) == kind_fluid) then
          call fluid_terms(cfg, st, kp, nl, wk_prs, wk_vol, wk_rs, wk_gbeta, i, ax, az, ar)
          ub = st%uo(i) + half * st%dudt(i)       ! (v^n + v^{n+1})/2
          wb = st%wo(i) + half * st%dwdt(i)
          do k = 1, n_terms
             bg%pp(k, i) = st%mass(i) * (ax(k) * ub + az(k) * wb)
          end do
          bg%pp(bt_compression, i) = st%mass(i) * wk_prs(i) * ar(1)
          bg%pp(bt_compression_wall, i) = st%mass(i) * wk_prs(i) * ar(2)
          bg%pp(bt_diffusion, i) = st%mass(i) * wk_prs(i) * ar(3)
          if (cfg%i_algorithm == 1) then
             bg%pp(bt_xsph, i) = st%mass(i) * cfg%g * st%zcor(i)
             bg%pp(bt_integrator, i) = st%mass(i) * cfg%g * (st%w(i) - wb)
          end if
          ! the terms must add up to the rates of sph_ac
          amax = max(amax, abs(st%dudt(i)), abs(st%dwdt(i)))
          dmax = max(dmax, abs(sum(ax) - st%dudt(i)), abs(sum(az) - cfg%g - st%dwdt(i)))
          rmax = max(rmax, abs(st%drhodt(i)))
          drmax = max(drmax, abs(ar(1) + ar(2) + ar(3) - st%drhodt(i)))
       else if (dbc .and. cfg%ibc == bc_dynamic) then
          ! DBC particle: its elastic energy changes by p/rho^2 drho (continuity over its
          ! fluid neighbours), and the clamp at rho0 (sph_step) makes a jump
          bg%pp(bt_compression_bound, i) = st%mass(i) * wk_prs(i) * st%drhodt(i)
          if (cfg%i_algorithm == 1) then
             rnew = st%rhoo(i) + dt * st%drhodt(i)
          else
             epsr = -st%drhodt(i) / st%rho(i)
             rnew = st%rhoo(i) * (2.0_wp - epsr * dt) / (2.0_wp + epsr * dt)
          end if
          if (rnew < cfg%rho0) bg%pp(bt_clamp, i) = st%mass(i) / dt * &
               (elastic_energy(cfg%i_eos, cfg%rho0, cfg%b_tait, cfg%rho0, cfg%gamma, st%cs0) &
               - elastic_energy(cfg%i_eos, rnew, cfg%b_tait, cfg%rho0, cfg%gamma, st%cs0))
       end if
    end do
    !$omp end parallel do
    ! Serial sum in slot order: the same for every thread count.
    tot = 0.0_wp
    do i = 1, st%np
       tot = tot + bg%pp(:, i)
    end do
    bg%work = bg%work + dt * tot
    bg%steps = bg%steps + 1.0_wp
    if (amax > 0.0_wp) bg%mismatch = max(bg%mismatch, dmax / amax)
    if (rmax > 0.0_wp) bg%mismatch_rho = max(bg%mismatch_rho, drmax / rmax)
  end subroutine budget_accumulate

  !> The acceleration of fluid particle i by term (ax, az; gravity in the pressure
  !> slot's complement: the caller adds -g) and its continuity sums ar = [fluid
  !> pairs, boundary pairs, density diffusion], with the pair arithmetic of sph_ac's
  !> artificial_pairs / laminar_pairs / tensile_pairs / wall_pairs (seed Eq. 4-6, 10)
  !> and of sph_ac_modern::modern_pairs (the corrected pressure gradient goes to the
  !> pressure term), KGC applied to the SPH pairs as in fluid_sums.
  subroutine fluid_terms(cfg, st, kp, nl, prs, vol, rs, gbeta, i, ax, az, ar)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(in) :: st
    type(kernel_params), intent(in) :: kp
    type(neighbour_list), intent(in) :: nl
    real(wp), intent(in) :: prs(:), vol(:), rs(:), gbeta(:)
    integer, intent(in) :: i
    real(wp), intent(out) :: ax(n_terms), az(n_terms), ar(3)
    integer(jk) :: jn(chunk)   ! padded entries (the particle itself, r = 0) add exact zeros
    real(wp) :: drx(chunk), drz(chunk), rr2(chunk), pw(chunk), frx(chunk), frz(chunk), inr(chunk)
    integer :: k0, kend, kfl, m, k, j, tp, tv, tf
    real(wp) :: eta2, fix, fiz, dux, duz, dot, rinv, inv_r2e, rsum, mj, pvisc, lam, sx, sz, cf, tw
    real(wp) :: fx, fz, gx, gz, alpha, c2, mx, mz, mr, me
    logical :: laminar, repulsive, jfluid, jfixed
    type(modern_params) :: md

    ax = 0.0_wp; az = 0.0_wp; ar = 0.0_wp
    eta2 = 0.01_wp * kp%h * kp%h                   ! eta^2 = 0.01 h^2 (seed Eq. 6)
    laminar = (cfg%i_viscos == 2 .or. cfg%i_viscos == 3)
    alpha = 0.0_wp
    if (cfg%i_viscos == 1) alpha = cfg%viscos_val
    repulsive = (cfg%ibc == bc_repulsive)
    md = modern_setup(cfg, st%cs0, kp%h)
    kfl = nl%first(i) + nl%nfl(i)                  ! first boundary entry
    kend = nl%first(i + 1) - 1
    if (repulsive) kend = kfl - 1
    ! SPH pairs: fluid neighbours and, under DBC, boundary neighbours
    do k0 = nl%first(i), kend, chunk
       m = min(chunk, kend - k0 + 1)
       call load_chunk(nl, kp, st%x, st%z, i, k0, m, jn, drx, drz, rr2, pw, frx, frz, inr)
       do k = 1, m
          j = int(jn(k))
          fix = frx(k); fiz = frz(k)
          if (cfg%i_kernel_correction == 2) then   ! KGC: L_i grad W (docs/spec/numerics.md §corrections)
             gx = st%l11(i) * fix + st%l12(i) * fiz
             gz = st%l21(i) * fix + st%l22(i) * fiz
             fix = gx; fiz = gz
          end if
          jfluid = (k0 + k - 1 < kfl)
          jfixed = (st%kind(j) == kind_fixed)
          tp = bt_pressure; tf = 0
          if (.not. jfluid) then
             tp = merge(bt_pressure_wall, bt_pressure_moving, jfixed)
             tf = merge(bt_wall_friction, bt_moving_friction, jfixed)
          end if
          dux = st%u(i) - st%u(j)
          duz = st%w(i) - st%w(j)
          rinv = 1.0_wp / ((rr2(k) + eta2) * (st%rho(i) + st%rho(j)))
          inv_r2e = rinv * (st%rho(i) + st%rho(j))
          rsum = rinv * (rr2(k) + eta2)
          dot = drx(k) * dux + drz(k) * duz
          mj = st%mass(j)
          ! continuity, seed Eq. 4
          if (jfluid) then
             ar(1) = ar(1) + mj * (dux * fix + duz * fiz)
          else
             ar(2) = ar(2) + mj * (dux * fix + duz * fiz)
          end if
          ! pressure, seed Eq. 5
          cf = mj * (prs(i) + prs(j))
          ax(tp) = ax(tp) - cf * fix
          az(tp) = az(tp) - cf * fiz
          if (kp%tensile) then
             tw = pw(k) * kp%inv_wdp
             cf = mj * ((rs(i) + rs(j)) * tw**4)
             ax(bt_tensile) = ax(bt_tensile) - cf * fix
             az(bt_tensile) = az(bt_tensile) - cf * fiz
          end if
          if (laminar) then
             ! Lo & Shao laminar term and SPS stress divergence (seed Eq. 10)
             lam = mj * 4.0_wp * cfg%viscos_val * rsum * (drx(k) * fix + drz(k) * fiz) * inv_r2e
             sx = mj * ((st%sps_xx(i) + st%sps_xx(j)) * fix + (st%sps_xz(i) + st%sps_xz(j)) * fiz)
             sz = mj * ((st%sps_xz(i) + st%sps_xz(j)) * fix + (st%sps_zz(i) + st%sps_zz(j)) * fiz)
             if (jfluid) then
                ax(bt_laminar) = ax(bt_laminar) + lam * dux
                az(bt_laminar) = az(bt_laminar) + lam * duz
                ax(bt_sps) = ax(bt_sps) + sx
                az(bt_sps) = az(bt_sps) + sz
             else
                ax(tf) = ax(tf) + lam * dux + sx
                az(tf) = az(tf) + lam * duz + sz
             end if
          else
             ! Pi_ij = -alpha c_ij mu_ij / rho_ij on approaching pairs (seed Eq. 6)
             pvisc = 0.0_wp
             if (dot < 0.0_wp) pvisc = -alpha * (st%cs(i) + st%cs(j)) * (kp%h * dot * inv_r2e) * rsum
             tv = bt_artificial
             if (.not. jfluid) tv = tf
             ax(tv) = ax(tv) - mj * pvisc * fix
             az(tv) = az(tv) - mj * pvisc * fiz
          end if
       end do
       if (md%diffusion .or. md%corrected .or. md%difference) then
          ! sph_ac_modern: the corrected pressure gradient's difference from the plain one and
          ! the density diffusion, with the hot loop's own arithmetic
          mx = 0.0_wp; mz = 0.0_wp; mr = 0.0_wp; me = 0.0_wp
          call modern_pairs(md, i, m, max(0, min(m, kfl - k0)), jn, drx, drz, rr2, frx, frz, st%u, st%w, &
               st%rho, st%p, st%mass, vol, prs, st%l11, st%l12, st%l21, st%l22, gbeta, mx, mz, mr, me)
          ax(bt_pressure) = ax(bt_pressure) + mx
          az(bt_pressure) = az(bt_pressure) + mz
          ar(3) = ar(3) + mr
       end if
    end do
    if (.not. repulsive) return
    ! Repulsive walls (iBC = 1, docs/spec/numerics.md §repulsive): force and wall viscosity
    do k0 = kfl, nl%first(i + 1) - 1, chunk
       m = min(chunk, nl%first(i + 1) - k0)
       call load_chunk(nl, kp, st%x, st%z, i, k0, m, jn, drx, drz, rr2, pw, frx, frz, inr)
       do k = 1, m
          if (inr(k) < 0.5_wp) cycle
          j = int(jn(k))
          jfixed = (st%kind(j) == kind_fixed)
          dux = st%u(i) - st%u(j)
          duz = st%w(i) - st%w(j)
          call repulsive_force(cfg, st%cs0, kp%h, drx(k), drz(k), dux, duz, st%cs(i), st%z(i), &
               st%bnx(st%id(j)), st%bnz(st%id(j)), st%bdb_minus(st%id(j)), st%bdb_plus(st%id(j)), &
               st%z(j), st%u(j), st%w(j), fx, fz)
          lam = vol(i) * cfg%visc_wall * (drx(k) * frx(k) + drz(k) * frz(k)) / (rr2(k) + eta2)
          tv = merge(bt_wall_viscosity, bt_moving_viscosity, jfixed)
          if (jfixed) then
             ! the part at v_ij = 0 (eps_u = 0, full strength) has the potential of
             ! wall_potential; the rest depends on the velocity
             call repulsive_force(cfg, st%cs0, kp%h, drx(k), drz(k), 0.0_wp, 0.0_wp, st%cs(i), st%z(i), &
                  st%bnx(st%id(j)), st%bnz(st%id(j)), st%bdb_minus(st%id(j)), st%bdb_plus(st%id(j)), &
                  st%z(j), st%u(j), st%w(j), gx, gz)
             ! A ~ c_i^2 at v_ij = 0: the part with c0 has a potential of the position alone
             c2 = (st%cs0 / st%cs(i))**2
             ax(bt_wall_force) = ax(bt_wall_force) + c2 * gx
             az(bt_wall_force) = az(bt_wall_force) + c2 * gz
             ax(bt_wall_stiffness) = ax(bt_wall_stiffness) + (1.0_wp - c2) * gx
             az(bt_wall_stiffness) = az(bt_wall_stiffness) + (1.0_wp - c2) * gz
             ax(bt_wall_damping) = ax(bt_wall_damping) + (fx - gx)
             az(bt_wall_damping) = az(bt_wall_damping) + (fz - gz)
          else
             ax(bt_moving_force) = ax(bt_moving_force) + fx
             az(bt_moving_force) = az(bt_moving_force) + fz
          end if
          ax(tv) = ax(tv) + lam * dux
          az(tv) = az(tv) + lam * duz
       end do
    end do
  end subroutine fluid_terms
end module sph_budget

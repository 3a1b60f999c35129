!> Rates of change: the SPH pair sums (SPHysics ac / celij / self).
!>
!> Every particle gathers over its own neighbour list (sph_neighbours): its
!> sums are kept in registers and only its own rates are written, so the
!> loop over particles is trivially parallel and deterministic. The options
!> are dispatched per particle, outside the pair loops: one pair loop per
!> viscosity model (artificial, laminar/SPS), KGC applied to the chunk of
!> kernel gradients before the loop, a separate loop for the repulsive wall
!> force. Every pair term is the arithmetic of SPHysics' pair (seed Eq. 4-7,
!> 10), evaluated from particle i's side; for j's side the operands swap
!> (r_ji = -r_ij exactly), so the pair terms are exactly antisymmetric.
module sph_ac
  use sph_kinds, only: wp
  use sph_types, only: sph_config, sph_state, kind_fluid, kind_floating
  use sph_kernel, only: kernel_params
  use sph_neighbours, only: neighbour_list, chunk, jk, load_chunk
  use sph_boundary, only: bc_repulsive, repulsive_force
  use sph_riemann, only: riemann_eos, riemann_none, riemann_conservative, riemann_nonconservative
  use sph_pair_types, only: ac_work, pair_options, sums
  use sph_ac_riemann, only: riemann_fields, conservative_rates, nonconservative_pairs, conservative_pairs
  use sph_ac_floating, only: floating_sums, boundary_pair_vmax
  use sph_ac_modern, only: modern_setup, modern_pairs
  use sph_ac_fused, only: fused_applies, fused_fluid_pairs
  use sph_divide, only: ensure_real
  use, intrinsic :: ieee_arithmetic, only: ieee_value, ieee_quiet_nan
  !$ use omp_lib, only: omp_get_max_threads, omp_get_thread_num
  implicit none
  private

  integer, parameter, public :: visc_artificial = 1
  integer, parameter, public :: visc_laminar = 2
  integer, parameter, public :: visc_laminar_sps = 3
  integer, parameter, public :: kc_none = 0
  integer, parameter, public :: kc_shepard = 1
  integer, parameter, public :: kc_gradient = 2

  public :: ac_work  ! (sph_pair_types) for the modules that hold an evaluation's work arrays
  public :: ac_rates, derived_fields

contains

  !> P/rho^2, m/rho and the tensile coefficient R (Monaghan 2000;
  !> docs/spec/numerics.md §pairs) of every particle.
  subroutine derived_fields(st, wk)
    type(sph_state), intent(in) :: st
    type(ac_work), intent(inout) :: wk
    integer :: s
    real(wp) :: pr, r2
    if (allocated(wk%prs)) then
       if (size(wk%prs) /= st%np) deallocate (wk%prs, wk%vol, wk%rs)
    end if
    if (.not. allocated(wk%prs)) allocate (wk%prs(st%np), wk%vol(st%np), wk%rs(st%np))
    !$omp parallel do schedule(static) private(pr, r2)
    do s = 1, st%np
       pr = st%p(s)
       r2 = st%rho(s) * st%rho(s)
       wk%prs(s) = pr / r2
       wk%vol(s) = st%mass(s) / st%rho(s)
       if (pr > 0.0_wp) then
          wk%rs(s) = 0.01_wp * pr / r2
       else
          wk%rs(s) = 0.2_wp * abs(pr) / r2
       end if
    end do
    !$omp end parallel do
  end subroutine derived_fields

  !> Pair-sum rates of every active particle (gravity excluded): continuity
  !> (seed Eq. 4); momentum (Eq. 5) with artificial viscosity (Eq. 6), laminar
  !> viscosity (Lo & Shao 2002) and the SPS stress (Eq. 10-12, lagged by one
  !> evaluation), the tensile correction (Monaghan 2000) for the kernels that
  !> need it; XSPH (Eq. 7), with the Shepard normalisation for KC; thermal
  !> energy; the repulsive wall force for iBC = 1; and the velocity gradient
  !> (with KGC if selected; laminar and SPS only). Needs `derived_fields` and, for KGC, the L
  !> matrices of this state. Gravity is added to the fluid's dw/dt. Returns
  !> the reductions of the time step (docs/spec/numerics.md §timestep): vmax =
  !> max r.v/(r^2 + eta^2) over the SPH pairs, csmax = max cs over the active
  !> fluid, and imax, the original index of the fluid particle with the largest
  !> pair force |a|^2 (gravity excluded; the smallest index of equal ones).
  subroutine ac_rates(cfg, st, kp, nl, wk, vmax, csmax, imax)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(kernel_params), intent(in) :: kp
    type(neighbour_list), intent(in) :: nl
    type(ac_work), intent(inout) :: wk
    real(wp), intent(out) :: vmax, csmax
    integer, intent(out) :: imax
    type(pair_options) :: op
    type(sums) :: sm
    integer :: i, nth, me, best_id
    logical :: fluid
    real(wp) :: f2, best_f, fmax

    op%h = kp%h
    op%eta2 = 0.01_wp * kp%h * kp%h              ! eta^2 = 0.01 h^2 (seed Eq. 6)
    op%laminar = (cfg%i_viscos == visc_laminar .or. cfg%i_viscos == visc_laminar_sps)
    op%repulsive = (cfg%ibc == bc_repulsive)
    op%kgc = (cfg%i_kernel_correction == kc_gradient)
    op%kc = (cfg%i_kernel_correction == kc_shepard)
    op%tensile = kp%tensile
    if (cfg%i_viscos == visc_artificial) op%alpha = cfg%viscos_val
    if (op%laminar) op%nu = cfg%viscos_val
    op%visc_wall = cfg%visc_wall
    op%cs0 = st%cs0
    op%eps = cfg%eps
    op%riemann = cfg%i_riemann
    op%md = modern_setup(cfg, st%cs0, kp%h)
    op%modern = (op%md%diffusion .or. op%md%corrected .or. op%md%difference)
    if (cfg%i_compat == 1 .and. cfg%lattice == 2 .and. st%fb%n > 0) op%wall_factor = 0.5_wp
    call ensure_real(wk%gbeta, st%np)   ! set by modern_matrices where it is used
    if (op%riemann /= riemann_none) then
       op%tvd = (cfg%i_tvd == 1)
       op%beta = cfg%beta_lim
       op%compat = (cfg%i_compat == 1)
       op%re = riemann_eos(cfg%i_eos, cfg%b_tait, cfg%rho0, cfg%gamma, st%cs0)
       op%tensile = .false.       ! computed but not used by SPHysics' Riemann routines
       call riemann_fields(op, st, wk)
    end if
    op%fused = fused_applies(kp, op)

    vmax = 0.0_wp
    csmax = 0.0_wp
    nth = 1
    !$ nth = omp_get_max_threads()
    if (allocated(wk%best_f)) then
       if (size(wk%best_f) < nth) deallocate (wk%best_f, wk%best_id)
    end if
    if (.not. allocated(wk%best_f)) allocate (wk%best_f(nth), wk%best_id(nth))
    wk%best_f = -1.0_wp
    wk%best_id = huge(1)
    ! The largest force: each thread keeps its own (|a|^2, id) maximum, combined below
    ! in a fixed order, so that the result does not depend on the schedule.
    !$omp parallel private(sm, fluid, f2, me, best_f, best_id)
    me = 1
    !$ me = omp_get_thread_num() + 1
    best_f = -1.0_wp
    best_id = huge(1)
    !$omp do schedule(dynamic, 64) reduction(max:vmax, csmax)
    do i = 1, st%np
       sm = sums()
       fluid = (st%kind(i) == kind_fluid)
       if (st%iflag(i) /= 0) then
          if (fluid) then
             call fluid_sums(cfg, st, kp, nl, wk, op, i, sm)
          else if (st%kind(i) == kind_floating) then
             call floating_sums(cfg, st, kp, nl, wk, op, i, sm)
             if (op%repulsive .and. allocated(st%fb%pfx)) then
                st%fb%pfx(st%id(i)) = sm%frx
                st%fb%pfz(st%id(i)) = sm%frz
                st%fb%pnc(st%id(i)) = sm%nc
             end if
          else
             call boundary_sums(st, kp, nl, op%eta2, i, sm)
          end if
       end if
       if (op%riemann == riemann_conservative) call conservative_rates(op, st, i, fluid, sm)
       if (op%tvd) st%tvd_new(:, i) = sm%tg
       st%dudt(i) = sm%ax
       st%dwdt(i) = sm%az
       if (fluid .and. st%iflag(i) /= 0) then
          f2 = sm%ax * sm%ax + sm%az * sm%az
          if (f2 > best_f .or. (f2 == best_f .and. st%id(i) < best_id)) then
             best_f = f2
             best_id = st%id(i)
          end if
          csmax = max(csmax, st%cs(i))
          if (op%riemann == riemann_conservative) then
             st%dwdt(i) = sm%az - cfg%g * st%mass(i)   ! dQ/dt = ... + M g
          else
             st%dwdt(i) = sm%az - cfg%g
          end if
       end if
       st%drhodt(i) = sm%ar
       st%dtedt(i) = sm%ate
       st%xcor(i) = op%eps * sm%uxs
       st%zcor(i) = op%eps * sm%wxs
       if (op%laminar) then
          st%dudx(i) = sm%gxx; st%dudz(i) = sm%gxz; st%dwdx(i) = sm%gzx; st%dwdz(i) = sm%gzz
       end if
       vmax = max(vmax, sm%vmax)
    end do
    !$omp end do
    wk%best_f(me) = best_f
    wk%best_id(me) = best_id
    !$omp end parallel
    if (op%compat .and. op%repulsive .and. st%fb%n > 0) vmax = max(vmax, boundary_pair_vmax(st, op%h, op%eta2))
    fmax = maxval(wk%best_f)
    imax = minval(wk%best_id, mask=(wk%best_f == fmax))
    ! The MUSCL gradients of this evaluation are used by the next one (docs/spec/riemann.md §riemann).
    if (op%tvd) st%tvd_g = st%tvd_new
  end subroutine ac_rates

  !> The sums of fluid particle i over its SPH neighbours (fluid and, under
  !> DBC, boundary particles) and, under iBC = 1, its wall neighbours.
  subroutine fluid_sums(cfg, st, kp, nl, wk, op, i, sm)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(in) :: st
    type(kernel_params), intent(in) :: kp
    type(neighbour_list), intent(in) :: nl
    type(ac_work), intent(in) :: wk
    type(pair_options), intent(in) :: op
    integer, intent(in) :: i
    type(sums), intent(inout) :: sm
    integer(jk) :: jn(chunk)
    real(wp) :: drx(chunk), drz(chunk), rr2(chunk), pw(chunk), frx(chunk), frz(chunk), inr(chunk)
    integer :: k0, kend, m

    kend = nl%first(i + 1) - 1
    if (op%repulsive) kend = nl%first(i) + nl%nfl(i) - 1
    if (op%fused) then
       ! the kernel inside the pair loop, one loop per kernel x viscosity model (sph_ac_fused)
       call fused_fluid_pairs(kp, op, nl%j, nl%first(i), kend, i, nl%lx, nl%half_lx, st%x, st%z, st%u, st%w, &
            st%rho, st%cs, st%mass, wk%vol, wk%prs, wk%rs, st%sps_xx, st%sps_xz, st%sps_zz, sm)
    else
       do k0 = nl%first(i), kend, chunk
          m = min(chunk, kend - k0 + 1)
          call load_chunk(nl, kp, st%x, st%z, i, k0, m, jn, drx, drz, rr2, pw, frx, frz, inr)
          if (op%kgc) call correct_gradients(st, i, m, frx, frz)
          if (op%riemann == riemann_nonconservative) then
             call nonconservative_pairs(op, i, m, jn, drx, drz, rr2, pw, frx, frz, inr, st%u, st%w, st%rho, &
                  st%mass, wk%vol, wk%phi, st%tvd_g, st%sps_xx, st%sps_xz, st%sps_zz, sm)
          else if (op%riemann == riemann_conservative) then
             call conservative_pairs(op, i, m, jn, drx, drz, rr2, pw, frx, frz, inr, st%u, st%w, st%rho, &
                  st%mass, st%vol, wk%phi, st%tvd_g, sm)
          else if (op%laminar) then
             call laminar_pairs(kp, op, i, m, jn, drx, drz, rr2, pw, frx, frz, inr, st%u, st%w, st%rho, &
                  st%mass, wk%vol, wk%prs, wk%rs, st%sps_xx, st%sps_xz, st%sps_zz, sm)
          else
             call artificial_pairs(kp, op, i, m, jn, drx, drz, rr2, pw, frx, frz, inr, st%u, st%w, st%rho, st%cs, &
                  st%mass, wk%vol, wk%prs, wk%rs, sm)
          end if
          ! the low-dissipation terms (sph_ac_modern), fluid neighbours = the first nfl entries
          if (op%modern) call modern_pairs(op%md, i, m, max(0, min(m, nl%first(i) + nl%nfl(i) - k0)), jn, &
               drx, drz, rr2, frx, frz, st%u, st%w, st%rho, st%p, st%mass, wk%vol, wk%prs, st%l11, st%l12, &
               st%l21, st%l22, wk%gbeta, sm%ax, sm%az, sm%ar, sm%ate)
       end do
    end if
    if (op%kc) then
       ! Kernel (Shepard) correction of XSPH (docs/spec/numerics.md §corrections)
       sm%wsum = sm%wsum + kp%adh * wk%vol(i)
       if (sm%wsum >= 0.1_wp) then
          sm%uxs = sm%uxs / sm%wsum
          sm%wxs = sm%wxs / sm%wsum
       end if
    end if
    if (op%repulsive) then
       do k0 = nl%first(i) + nl%nfl(i), nl%first(i + 1) - 1, chunk
          m = min(chunk, nl%first(i + 1) - k0)
          call load_chunk(nl, kp, st%x, st%z, i, k0, m, jn, drx, drz, rr2, pw, frx, frz, inr)
          call wall_pairs(cfg, st, wk, op, i, m, jn, drx, drz, rr2, frx, frz, inr, sm)
       end do
    end if
  end subroutine fluid_sums

  !> Boundary particle i (dynamic boundary): continuity over its fluid
  !> neighbours only (seed Eq. 4, no kernel correction for boundaries).
  subroutine boundary_sums(st, kp, nl, eta2, i, sm)
    type(sph_state), intent(in) :: st
    type(kernel_params), intent(in) :: kp
    type(neighbour_list), intent(in) :: nl
    real(wp), intent(in) :: eta2
    integer, intent(in) :: i
    type(sums), intent(inout) :: sm
    integer(jk) :: jn(chunk)
    real(wp) :: drx(chunk), drz(chunk), rr2(chunk), pw(chunk), frx(chunk), frz(chunk), inr(chunk)
    integer :: k0, kend, m, k
    integer(jk) :: j
    real(wp) :: dux, duz, dot, ar, vm, ui, wi
    ! the fluid neighbours, then the floating-body particles that a wall particle lists
    ! under DBC (none without floating bodies)
    kend = nl%first(i + 1) - 1
    ui = st%u(i); wi = st%w(i)
    do k0 = nl%first(i), kend, chunk
       m = min(chunk, kend - k0 + 1)
       call load_chunk(nl, kp, st%x, st%z, i, k0, m, jn, drx, drz, rr2, pw, frx, frz, inr)
       ar = 0.0_wp
       vm = -huge(1.0_wp)
       !$omp simd private(j, dux, duz, dot) reduction(+:ar) reduction(max:vm)
       do k = 1, m
          j = jn(k)
          dux = ui - st%u(j)
          duz = wi - st%w(j)
          dot = drx(k) * dux + drz(k) * duz
          vm = max(vm, merge(dot * (1.0_wp / (rr2(k) + eta2)), -huge(1.0_wp), inr(k) > 0.0_wp))
          ar = ar + st%mass(j) * (dux * frx(k) + duz * frz(k))
       end do
       sm%ar = sm%ar + ar
       sm%vmax = max(sm%vmax, vm)
    end do
  end subroutine boundary_sums

  !> KGC: grad W -> L_i grad W for the chunk (docs/spec/numerics.md §corrections).
  pure subroutine correct_gradients(st, i, m, frx, frz)
    type(sph_state), intent(in) :: st
    integer, intent(in) :: i, m
    real(wp), intent(inout) :: frx(chunk), frz(chunk)
    integer :: k
    real(wp) :: l11, l12, l21, l22, fx, fz
    l11 = st%l11(i); l12 = st%l12(i); l21 = st%l21(i); l22 = st%l22(i)
    !$omp simd private(fx, fz)
    do k = 1, m
       fx = frx(k); fz = frz(k)
       frx(k) = l11 * fx + l12 * fz
       frz(k) = l21 * fx + l22 * fz
    end do
  end subroutine correct_gradients

  !> Pair terms with artificial viscosity (seed Eq. 5-7): continuity, pressure,
  !> Pi_ij (approaching pairs), tensile term, thermal energy, XSPH, the Shepard
  !> sum of KC and the velocity gradient.
  !> The particle fields come as plain arrays (slot order): gfortran does not
  !> vectorise gathers from derived-type components.
  subroutine artificial_pairs(kp, op, i, m, jn, drx, drz, rr2, pw, frx, frz, inr, u, w, rho, cs, mass, vol, &
       prs, rs, sm)
    type(kernel_params), intent(in) :: kp
    type(pair_options), intent(in) :: op
    real(wp), intent(in) :: u(*), w(*), rho(*), cs(*), mass(*), vol(*), prs(*), rs(*)
    integer, intent(in) :: i
    integer, intent(in) :: m
    integer(jk), intent(in) :: jn(chunk)
    real(wp), intent(in) :: drx(chunk), drz(chunk), rr2(chunk), pw(chunk)
    real(wp), intent(in) :: frx(chunk), frz(chunk), inr(chunk)
    type(sums), intent(inout) :: sm
    integer :: k
    integer(jk) :: j
    real(wp) :: ui, wi, rhoi, csi, prsi, rsi, fix, fiz, dux, duz, dot, inv_r2e, mj, vj, rhoj
    real(wp) :: pterm, pvisc, mu, cf, xsph, rsum, vf, rinv
    real(wp) :: ax, az, ar, ate, uxs, wxs, wsum, vm
    ui = u(i); wi = w(i); rhoi = rho(i); csi = cs(i); prsi = prs(i); rsi = rs(i)
    ax = 0; az = 0; ar = 0; ate = 0; uxs = 0; wxs = 0; wsum = 0
    vm = -huge(1.0_wp)
    !$omp simd private(j, fix, fiz, dux, duz, dot, inv_r2e, mj, vj, rhoj, pterm, pvisc, mu, cf, &
    !$omp& xsph, rsum, vf, rinv) reduction(+:ax, az, ar, ate, uxs, wxs, wsum) reduction(max:vm)
    do k = 1, m
       j = jn(k)
       fix = frx(k); fiz = frz(k)
       dux = ui - u(j)
       duz = wi - w(j)
       rhoj = rho(j)
       ! one division for 1/(r^2 + eta^2) and 1/(rho_i + rho_j)
       rinv = 1.0_wp / ((rr2(k) + op%eta2) * (rhoi + rhoj))
       inv_r2e = rinv * (rhoi + rhoj)
       rsum = rinv * (rr2(k) + op%eta2)
       dot = drx(k) * dux + drz(k) * duz
       vm = max(vm, merge(dot * inv_r2e, -huge(1.0_wp), inr(k) > 0.0_wp))
       mj = mass(j); vj = vol(j)
       vf = dux * fix + duz * fiz
       ! Continuity, seed Eq. 4: drho_i/dt = sum_j m_j (v_i - v_j).grad_i W_ij
       ar = ar + mj * vf
       ! Momentum, seed Eq. 5: pressure, artificial viscosity (Eq. 6), tensile term
       pterm = prsi + prs(j)
       ! Pi_ij = -alpha c_ij mu_ij / rho_ij, mu_ij = h v.r/(r^2 + eta^2), approaching pairs only
       mu = op%h * dot * inv_r2e
       pvisc = -op%alpha * (csi + cs(j)) * mu * rsum * merge(1.0_wp, 0.0_wp, dot < 0.0_wp)
       cf = mj * (pterm + pvisc)
       ax = ax - cf * fix
       az = az - cf * fiz
       ! Thermal energy: de_i/dt = 1/2 sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2 + Pi_ij) v_ij.grad W
       ate = ate + 0.5_wp * mj * (pterm + pvisc) * vf
       ! XSPH, seed Eq. 7 (rho_bar = (rho_i + rho_j)/2)
       xsph = 2.0_wp * pw(k) * rsum
       uxs = uxs - mj * dux * xsph
       wxs = wxs - mj * duz * xsph
       wsum = wsum + vj * pw(k)
    end do
    if (op%tensile) call tensile_pairs(kp, m, jn, pw, frx, frz, mass, rsi, rs, ax, az)
    sm%ax = sm%ax + ax; sm%az = sm%az + az; sm%ar = sm%ar + ar; sm%ate = sm%ate + ate
    sm%uxs = sm%uxs + uxs; sm%wxs = sm%wxs + wxs; sm%wsum = sm%wsum + wsum
    sm%vmax = max(sm%vmax, vm)
  end subroutine artificial_pairs

  !> Pair terms with laminar viscosity (Lo & Shao 2002, seed Eq. 5 last term)
  !> and the SPS stress divergence sum_j m_j (tau_i/rho_i^2 + tau_j/rho_j^2).grad W
  !> (Eq. 10; the stresses are zero without SPS), plus the terms of
  !> `artificial_pairs` other than Pi_ij.
  subroutine laminar_pairs(kp, op, i, m, jn, drx, drz, rr2, pw, frx, frz, inr, u, w, rho, mass, vol, &
       prs, rs, sxx, sxz, szz, sm)
    type(kernel_params), intent(in) :: kp
    type(pair_options), intent(in) :: op
    real(wp), intent(in) :: u(*), w(*), rho(*), mass(*), vol(*), prs(*), rs(*), sxx(*), sxz(*), szz(*)
    integer, intent(in) :: i
    integer, intent(in) :: m
    integer(jk), intent(in) :: jn(chunk)
    real(wp), intent(in) :: drx(chunk), drz(chunk), rr2(chunk), pw(chunk)
    real(wp), intent(in) :: frx(chunk), frz(chunk), inr(chunk)
    type(sums), intent(inout) :: sm
    integer :: k
    integer(jk) :: j
    real(wp) :: ui, wi, rhoi, prsi, rsi, sxxi, sxzi, szzi, fix, fiz, dux, duz, dot, inv_r2e, mj, vj, rhoj
    real(wp) :: pterm, cf, xsph, rsum, vf, lam, sx, sz, four_nu, rinv
    real(wp) :: ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz, vm
    ui = u(i); wi = w(i); rhoi = rho(i); prsi = prs(i); rsi = rs(i)
    sxxi = sxx(i); sxzi = sxz(i); szzi = szz(i)
    four_nu = 4.0_wp * op%nu
    ax = 0; az = 0; ar = 0; ate = 0; uxs = 0; wxs = 0; wsum = 0; gxx = 0; gxz = 0; gzx = 0; gzz = 0
    vm = -huge(1.0_wp)
    !$omp simd private(j, fix, fiz, dux, duz, dot, inv_r2e, mj, vj, rhoj, pterm, cf, xsph, rsum, &
    !$omp& vf, lam, sx, sz, rinv) reduction(+:ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz) &
    !$omp& reduction(max:vm)
    do k = 1, m
       j = jn(k)
       fix = frx(k); fiz = frz(k)
       dux = ui - u(j)
       duz = wi - w(j)
       rhoj = rho(j)
       ! one division for 1/(r^2 + eta^2) and 1/(rho_i + rho_j)
       rinv = 1.0_wp / ((rr2(k) + op%eta2) * (rhoi + rhoj))
       inv_r2e = rinv * (rhoi + rhoj)
       rsum = rinv * (rr2(k) + op%eta2)
       dot = drx(k) * dux + drz(k) * duz
       vm = max(vm, merge(dot * inv_r2e, -huge(1.0_wp), inr(k) > 0.0_wp))
       mj = mass(j); vj = vol(j)
       vf = dux * fix + duz * fiz
       ar = ar + mj * vf                                        ! seed Eq. 4
       pterm = prsi + prs(j)
       cf = mj * pterm
       ax = ax - cf * fix
       az = az - cf * fiz
       ate = ate + 0.5_wp * mj * pterm * vf
       ! Laminar viscosity: m_j 4 nu r.grad W / ((rho_i + rho_j)(r^2 + eta^2)) v_ij
       lam = mj * four_nu * rsum * (drx(k) * fix + drz(k) * fiz) * inv_r2e
       ax = ax + lam * dux
       az = az + lam * duz
       ! SPS stress divergence (Eq. 10)
       sx = (sxxi + sxx(j)) * fix + (sxzi + sxz(j)) * fiz
       sz = (sxzi + sxz(j)) * fix + (szzi + szz(j)) * fiz
       ax = ax + mj * sx
       az = az + mj * sz
       xsph = 2.0_wp * pw(k) * rsum                           ! seed Eq. 7
       uxs = uxs - mj * dux * xsph
       wxs = wxs - mj * duz * xsph
       wsum = wsum + vj * pw(k)
       gxx = gxx - vj * dux * fix
       gxz = gxz - vj * dux * fiz
       gzx = gzx - vj * duz * fix
       gzz = gzz - vj * duz * fiz
    end do
    if (op%tensile) call tensile_pairs(kp, m, jn, pw, frx, frz, mass, rsi, rs, ax, az)
    sm%ax = sm%ax + ax; sm%az = sm%az + az; sm%ar = sm%ar + ar; sm%ate = sm%ate + ate
    sm%uxs = sm%uxs + uxs; sm%wxs = sm%wxs + wxs; sm%wsum = sm%wsum + wsum
    sm%gxx = sm%gxx + gxx; sm%gxz = sm%gxz + gxz; sm%gzx = sm%gzx + gzx; sm%gzz = sm%gzz + gzz
    sm%vmax = max(sm%vmax, vm)
  end subroutine laminar_pairs

  !> Tensile correction (Monaghan 2000; docs/spec/numerics.md §pairs) of the
  !> Gaussian and cubic kernels: a_i -= sum_j m_j (R_i + R_j) (W_ij/W(dp))^4 grad_i W.
  pure subroutine tensile_pairs(kp, m, jn, pw, frx, frz, mass, rsi, rs, ax, az)
    type(kernel_params), intent(in) :: kp
    integer, intent(in) :: m
    integer(jk), intent(in) :: jn(chunk)
    real(wp), intent(in) :: pw(chunk), frx(chunk), frz(chunk), mass(*), rsi, rs(*)
    real(wp), intent(inout) :: ax, az
    integer :: k
    integer(jk) :: j
    real(wp) :: tw, cf, bx, bz
    bx = 0.0_wp; bz = 0.0_wp
    !$omp simd private(j, tw, cf) reduction(+:bx, bz)
    do k = 1, m
       j = jn(k)
       tw = pw(k) * kp%inv_wdp
       cf = mass(j) * ((rsi + rs(j)) * tw**4)
       bx = bx - cf * frx(k)
       bz = bz - cf * frz(k)
    end do
    ax = ax + bx
    az = az + bz
  end subroutine tensile_pairs

  !> Fluid particle i next to repulsive boundary particles: the wall force and
  !> the wall viscosity on the fluid particle only (docs/spec/numerics.md §repulsive).
  subroutine wall_pairs(cfg, st, wk, op, i, m, jn, drx, drz, rr2, frx, frz, inr, sm)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(in) :: st
    type(ac_work), intent(in) :: wk
    type(pair_options), intent(in) :: op
    integer, intent(in) :: i, m
    integer(jk), intent(in) :: jn(chunk)
    real(wp), intent(in) :: drx(chunk), drz(chunk), rr2(chunk), frx(chunk), frz(chunk), inr(chunk)
    type(sums), intent(inout) :: sm
    integer :: k, j, jb
    real(wp) :: dux, duz, fx, fz, lam, inv_r2e
    do k = 1, m
       if (inr(k) < 0.5_wp) cycle
       j = jn(k)
       jb = st%id(j)
       dux = st%u(i) - st%u(j)
       duz = st%w(i) - st%w(j)
       inv_r2e = 1.0_wp / (rr2(k) + op%eta2)
       call repulsive_force(cfg, op%cs0, op%h, drx(k), drz(k), dux, duz, st%cs(i), st%z(i), st%bnx(jb), &
            st%bnz(jb), st%bdb_minus(jb), st%bdb_plus(jb), st%z(j), st%u(j), st%w(j), fx, fz)
       fx = op%wall_factor * fx; fz = op%wall_factor * fz
       lam = wk%vol(i) * op%visc_wall * (drx(k) * frx(k) + drz(k) * frz(k)) * inv_r2e
       ! Riemann SPH: the fluid-wall pairs enter the viscous time-step metric too (measured:
       ! Case7's DT dt2 of the original is reproduced to 1e-5 only with them)
       if (op%riemann /= riemann_none) sm%vmax = max(sm%vmax, (drx(k) * dux + drz(k) * duz) * inv_r2e)
       if (op%riemann == riemann_conservative) then
          sm%bx = sm%bx + fx; sm%bz = sm%bz + fz
          sm%vx = sm%vx + lam * dux; sm%vz = sm%vz + lam * duz
       else
          sm%ax = sm%ax + fx + lam * dux
          sm%az = sm%az + fz + lam * duz
       end if
    end do
  end subroutine wall_pairs
end module sph_ac

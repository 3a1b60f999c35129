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
  use sph_kinds, only: wp, pi
  use sph_types, only: sph_config, sph_state, kind_fluid, kind_floating
  use sph_kernel, only: kernel_params
  use sph_neighbours, only: neighbour_list, chunk, jk, load_chunk
  use sph_boundary, only: bc_repulsive, repulsive_force
  use sph_riemann, only: riemann_eos, riemann_none, riemann_conservative, riemann_nonconservative, &
       beta_minmod, hllc_solve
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

  !> Per-particle quantities derived once per evaluation (slot order).
  type, public :: ac_work
     real(wp), allocatable :: prs(:)   !< P/rho^2
     real(wp), allocatable :: vol(:)   !< m/rho
     real(wp), allocatable :: rs(:)    !< tensile-correction coefficient R
     real(wp), allocatable :: best_f(:)  !< per thread: the largest |a|^2 ...
     integer, allocatable :: best_id(:)  !< ... and its particle (original index)
     !> Riemann SPH: the 4 reconstructed variables of every particle (
     !> docs/spec/riemann.md §riemann): (u, w, rho, e) non-conservative, (rho, rho u, rho w, E) conservative.
     real(wp), allocatable :: phi(:, :)
  end type ac_work

  !> Loop-invariant constants of the pair sums.
  type :: pair_options
     real(wp) :: h = 0.0_wp, eta2 = 0.0_wp, alpha = 0.0_wp, nu = 0.0_wp
     real(wp) :: visc_wall = 0.0_wp, cs0 = 0.0_wp, eps = 0.0_wp
     logical :: laminar = .false., repulsive = .false., kgc = .false., kc = .false., tensile = .false.
     ! Riemann SPH (docs/spec/riemann.md §riemann)
     integer :: riemann = riemann_none
     logical :: tvd = .false., compat = .false.
     real(wp) :: beta = 1.0_wp
     type(riemann_eos) :: re
  end type pair_options

  !> The sums of one particle.
  type :: sums
     real(wp) :: ax = 0.0_wp, az = 0.0_wp, ar = 0.0_wp, ate = 0.0_wp
     real(wp) :: uxs = 0.0_wp, wxs = 0.0_wp, wsum = 0.0_wp
     real(wp) :: gxx = 0.0_wp, gxz = 0.0_wp, gzx = 0.0_wp, gzz = 0.0_wp
     real(wp) :: vmax = -huge(1.0_wp)
     ! Riemann SPH, conservative: volume and mass sums; the wall force, laminar
     ! viscosity and wall viscosity as accelerations (docs/spec/riemann.md §riemann)
     real(wp) :: av = 0.0_wp, am = 0.0_wp, bx = 0.0_wp, bz = 0.0_wp, lx = 0.0_wp, lz = 0.0_wp
     real(wp) :: vx = 0.0_wp, vz = 0.0_wp
     real(wp) :: tg(8) = 0.0_wp   !< MUSCL gradients (d/dx, d/dz of the 4 variables)
     ! floating particle, iBC = 1: bed friction on its body and its contacts (docs/spec/bodies.md §friction)
     real(wp) :: frx = 0.0_wp, frz = 0.0_wp
     integer :: nc = 0
  end type sums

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
    if (op%riemann /= riemann_none) then
       op%tvd = (cfg%i_tvd == 1)
       op%beta = cfg%beta_lim
       op%compat = (cfg%i_compat == 1)
       op%re = riemann_eos(cfg%i_eos, cfg%b_tait, cfg%rho0, cfg%gamma, st%cs0)
       op%tensile = .false.       ! computed but not used by SPHysics' Riemann routines
       call riemann_fields(op, st, wk)
    end if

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

  !> The reconstructed variables of every particle (docs/spec/riemann.md §riemann):
  !> (u, w, rho, e) for the non-conservative, (rho, rho u, rho w, E) with
  !> E = rho (e + |v|^2/2) for the conservative formulation.
  subroutine riemann_fields(op, st, wk)
    type(pair_options), intent(in) :: op
    type(sph_state), intent(in) :: st
    type(ac_work), intent(inout) :: wk
    integer :: s
    if (allocated(wk%phi)) then
       if (size(wk%phi, 2) /= st%np) deallocate (wk%phi)
    end if
    if (.not. allocated(wk%phi)) allocate (wk%phi(4, st%np))
    if (op%riemann == riemann_conservative) then
       !$omp parallel do schedule(static)
       do s = 1, st%np
          wk%phi(1, s) = st%rho(s)
          wk%phi(2, s) = st%rho(s) * st%u(s)
          wk%phi(3, s) = st%rho(s) * st%w(s)
          wk%phi(4, s) = st%rho(s) * (st%te(s) + 0.5_wp * (st%u(s)**2 + st%w(s)**2))
       end do
       !$omp end parallel do
    else
       !$omp parallel do schedule(static)
       do s = 1, st%np
          wk%phi(1, s) = st%u(s)
          wk%phi(2, s) = st%w(s)
          wk%phi(3, s) = st%rho(s)
          wk%phi(4, s) = st%te(s)
       end do
       !$omp end parallel do
    end if
  end subroutine riemann_fields

  !> Conservative formulation (Vila; docs/spec/riemann.md §vila, SPHysics'
  !> correct_Conservative): the pair sums times V_i give dV/dt, dM/dt, dQ/dt
  !> and d(VE)/dt; the wall force (an acceleration) enters dQ/dt as M_i f.
  !> The laminar and wall viscosities are accelerations too, so they enter as
  !> M_i a; with i_compat = 1 as in SPHysics: the laminar term as V_i a
  !> (1/rho_i too small) and no wall viscosity. Gravity is added by the caller.
  pure subroutine conservative_rates(op, st, i, fluid, sm)
    type(pair_options), intent(in) :: op
    type(sph_state), intent(inout) :: st
    integer, intent(in) :: i
    logical, intent(in) :: fluid
    type(sums), intent(inout) :: sm
    real(wp) :: vi, mi
    if (.not. fluid .or. st%iflag(i) == 0) then
       st%dvoldt(i) = 0.0_wp
       st%dmassdt(i) = 0.0_wp
       return
    end if
    vi = st%vol(i)
    mi = st%mass(i)
    st%dvoldt(i) = vi * sm%av
    st%dmassdt(i) = vi * sm%am
    if (op%compat) then
       sm%ax = vi * sm%ax + mi * sm%bx + vi * sm%lx
       sm%az = vi * sm%az + mi * sm%bz + vi * sm%lz
    else
       sm%ax = vi * sm%ax + mi * (sm%bx + sm%lx + sm%vx)
       sm%az = vi * sm%az + mi * (sm%bz + sm%lz + sm%vz)
    end if
    sm%ate = vi * sm%ate
  end subroutine conservative_rates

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
    end do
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

  !> Floating-body particle i (docs/spec/bodies.md §bodies): the pair forces on it
  !> (forces, not accelerations: dudt, dwdt of a floating particle hold the force
  !> [N/m]; the body sums them, sph_floating), gathered from i's side only.
  !> iBC = 2: F_i = -m_i sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2 + Pi_ij + R f^4) grad_i W
  !> (laminar: + m_i m_j 4 nu r.grad W/((rho_i+rho_j)(r^2+eta^2)) v_ij) over fluid, wall
  !> and other bodies' particles; continuity (the DBC density) over the same neighbours.
  !> Pairs within the body are skipped (their sum is zero for a rigid body); under
  !> i_compat = 1 they are kept and the viscous term is added without the factor m_i,
  !> as the original does (an acceleration added to a force).
  !> iBC = 1: the reaction -m_j (f_j + a_v) of the repulsive force and wall viscosity
  !> that fluid neighbour j receives from i (docs/spec/numerics.md §repulsive, the same arithmetic with the
  !> operands swapped), and the boundary-boundary contact force of docs/spec/bodies.md §contact with the
  !> particles of walls and other bodies (no friction model, see sph_floating).
  subroutine floating_sums(cfg, st, kp, nl, wk, op, i, sm)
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
    integer :: k0, m, k, j, bi, bj, idi, idj
    real(wp) :: mi, mj, vfac, fx, fz, ar, dux, duz, dot, pterm, pvisc, rsum, inv_r2e, lam, ffx, ffz, cfx, cfz
    logical :: compat, touch

    compat = (cfg%i_compat == 1)
    idi = st%id(i)
    bi = body_of(st, idi)
    mi = st%mass(i)
    vfac = mi
    if (compat) vfac = 1.0_wp
    fx = 0.0_wp; fz = 0.0_wp; ar = 0.0_wp
    do k0 = nl%first(i), nl%first(i + 1) - 1, chunk
       m = min(chunk, nl%first(i + 1) - k0)
       call load_chunk(nl, kp, st%x, st%z, i, k0, m, jn, drx, drz, rr2, pw, frx, frz, inr)
       do k = 1, m
          if (inr(k) < 0.5_wp) cycle
          j = jn(k)
          idj = st%id(j)
          bj = 0
          if (st%kind(j) == kind_floating) bj = body_of(st, idj)
          dux = st%u(i) - st%u(j)
          duz = st%w(i) - st%w(j)
          inv_r2e = 1.0_wp / (rr2(k) + op%eta2)
          if (op%repulsive) then
             if (st%kind(j) == kind_fluid) then
                ! the force of i on fluid particle j (wall_pairs from j's side), reversed
                call repulsive_force(cfg, op%cs0, op%h, -drx(k), -drz(k), -dux, -duz, st%cs(j), st%z(j), &
                     st%bnx(idi), st%bnz(idi), st%bdb_minus(idi), st%bdb_plus(idi), st%z(i), st%u(i), &
                     st%w(i), ffx, ffz)
                lam = wk%vol(j) * op%visc_wall * (drx(k) * frx(k) + drz(k) * frz(k)) * inv_r2e
                fx = fx - st%mass(j) * (ffx - lam * dux)
                fz = fz - st%mass(j) * (ffz - lam * duz)
             else if (bj /= bi) then
                if (bj > 0 .and. idj < idi) then
                   ! j owns the pair (evaluated once with the normal of the later particle, i)
                   call contact_force(cfg, st, op, -drx(k), -drz(k), -dux, -duz, j, i, ffx, ffz, cfx, cfz, &
                        touch)
                   fx = fx - mi * ffx
                   fz = fz - mi * ffz
                   sm%frx = sm%frx - cfx
                   sm%frz = sm%frz - cfz
                else
                   call contact_force(cfg, st, op, drx(k), drz(k), dux, duz, i, j, ffx, ffz, cfx, cfz, touch)
                   fx = fx + st%mass(j) * ffx
                   fz = fz + st%mass(j) * ffz
                   sm%frx = sm%frx + cfx
                   sm%frz = sm%frz + cfz
                end if
                if (touch) sm%nc = sm%nc + 1
             end if
             cycle
          end if
          if (bj == bi) then
             if (.not. compat) cycle
          else
             ! continuity (seed Eq. 4) over every neighbour but the own body: the DBC density
             ar = ar + st%mass(j) * (dux * frx(k) + duz * frz(k))
             sm%vmax = max(sm%vmax, (drx(k) * dux + drz(k) * duz) * inv_r2e)
          end if
          mj = st%mass(j)
          pterm = wk%prs(i) + wk%prs(j)
          if (op%tensile) pterm = pterm + (wk%rs(i) + wk%rs(j)) * (pw(k) * kp%inv_wdp)**4
          rsum = 1.0_wp / (st%rho(i) + st%rho(j))
          fx = fx - mi * mj * pterm * frx(k)
          fz = fz - mi * mj * pterm * frz(k)
          if (op%laminar) then
             lam = mj * 4.0_wp * op%nu * rsum * (drx(k) * frx(k) + drz(k) * frz(k)) * inv_r2e
             fx = fx + vfac * lam * dux
             fz = fz + vfac * lam * duz
          else
             dot = drx(k) * dux + drz(k) * duz
             if (dot < 0.0_wp) then
                pvisc = -op%alpha * (st%cs(i) + st%cs(j)) * (op%h * dot * inv_r2e) * rsum
                fx = fx - vfac * mj * pvisc * frx(k)
                fz = fz - vfac * mj * pvisc * frz(k)
             end if
          end if
       end do
    end do
    sm%ax = fx
    sm%az = fz
    if (.not. op%repulsive) sm%ar = ar
  end subroutine floating_sums

  !> i_compat = 1, iBC = 1 with floating bodies: SPHysics' floating-body routines also
  !> sweep the boundary-boundary cells (docs/spec/bodies.md §bodies), and every pair they
  !> visit enters the viscous time-step metric max r.v/(r^2 + eta^2) (docs/spec/numerics.md §timestep), the pairs
  !> of a moving boundary particle (paddle, wedge, body) with any other boundary
  !> particle included (measured: Case6's DT dt2 of the original is reproduced only with
  !> the paddle-wall pairs). Pairs of two fixed particles give 0. A brute-force sweep
  !> over the moving particles (original indices nbf+1..nb) against all boundary ones.
  pure real(wp) function boundary_pair_vmax(st, h, eta2) result(vm)
    type(sph_state), intent(in) :: st
    real(wp), intent(in) :: h, eta2
    integer :: a, b, sa, sb
    real(wp) :: dx, dz, r2, four_h2
    vm = 0.0_wp
    four_h2 = 4.0_wp * h * h
    do a = st%nbf + 1, st%nb
       sa = st%slot(a)
       if (st%iflag(sa) == 0) cycle
       do b = 1, st%nb
          if (b == a) cycle
          sb = st%slot(b)
          dx = st%x(sa) - st%x(sb)
          if (st%x_period > 0.0_wp) then
             if (dx > 0.5_wp * st%x_period) dx = dx - st%x_period
             if (dx < -0.5_wp * st%x_period) dx = dx + st%x_period
          end if
          dz = st%z(sa) - st%z(sb)
          r2 = dx * dx + dz * dz
          if (r2 >= four_h2) cycle
          vm = max(vm, (dx * (st%u(sa) - st%u(sb)) + dz * (st%w(sa) - st%w(sb))) / (r2 + eta2))
       end do
    end do
  end function boundary_pair_vmax

  !> The body of floating particle id (0 when no bodies are set).
  pure integer function body_of(st, id) result(b)
    type(sph_state), intent(in) :: st
    integer, intent(in) :: id
    b = 0
    if (allocated(st%fb%body)) b = st%fb%body(id)
  end function body_of

  !> The boundary-boundary contact force per unit mass of the partner, on floating
  !> particle a from boundary particle b, with b's normal (docs/spec/bodies.md §contact,
  !> steps 1-6), and the bed friction of the pair: (ffx, ffz) = phi t_b [N/m] on a's
  !> body (already included in (fx, fz) as ffx/m_a), phi = -sgn(u_par) chi min(F_d, F_s)
  !> for r < 1, ... min(F_d, F_s + (F_d - F_s)(r - 1)) for r < 2, ... F_d beyond, with
  !> chi = 1 - |xi|/db, F_d = mu_a F_n m_a, u_par = (v_a - v_b).t_b, r = |u_par|/(1e-4 cs0),
  !> F_s = |N_a.t_b| (N_a: a's body's non-friction force per contact of the last update).
  !> A negative F_n (fast separation) gives no friction (the original's min then pushes
  !> along u_par; i_compat = 1). touch: the pair is a contact (chi > 0.5).
  !> (drx, drz) = r_a - r_b, (dux, duz) = v_a - v_b.
  subroutine contact_force(cfg, st, op, drx, drz, dux, duz, a, b, fx, fz, ffx, ffz, touch)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(in) :: st
    type(pair_options), intent(in) :: op
    real(wp), intent(in) :: drx, drz, dux, duz
    integer, intent(in) :: a, b
    real(wp), intent(out) :: fx, fz, ffx, ffz
    logical, intent(out) :: touch
    real(wp) :: nx, nz, psi, q, xi, db, un, beta, amp, epsz, epsu, fn, vnorm, tt
    real(wp) :: chi, fd, fs, upar, r, phi, tx, tz
    integer :: ida, idb, ka
    fx = 0.0_wp; fz = 0.0_wp; ffx = 0.0_wp; ffz = 0.0_wp
    touch = .false.
    ida = st%id(a); idb = st%id(b)
    nx = st%bnx(idb); nz = st%bnz(idb)
    psi = drx * nx + drz * nz
    if (psi > 0.0_wp) then
       q = psi / (2.0_wp * op%h)
    else if (psi < 0.0_wp) then
       q = 0.2_wp * abs(psi) / (2.0_wp * op%h)
    else
       q = 5.0e-4_wp
    end if
    xi = drx * nz - drz * nx
    db = st%bdb_minus(idb)
    if (xi > 0.0_wp) db = st%bdb_plus(idb)
    if (q >= 1.0_wp .or. abs(xi) >= db) return
    tt = nz * st%bnz(ida) + nx * st%bnx(ida)      ! t_a . t_b with t = (n_z, -n_x)
    if (abs(tt) < 0.6_wp) return
    un = dux * nx + duz * nz
    beta = cfg%coef / 10.0_wp
    if (un > 0.0_wp) then
       amp = (0.005_wp * op%cs0**2 / beta**2 - op%cs0 * un / beta) / op%h
    else
       amp = -10.0_wp * op%cs0 * un / (beta * op%h)
    end if
    ! The original's near-contact override q = 2.5e-7 (a 2000-fold force) only under
    ! i_compat = 1: it launches a body resting near a wall (Case8 with iBC = 1).
    if (cfg%i_compat == 1 .and. q < 0.2_wp .and. st%bp_minus(idb) /= idb .and. st%bp_plus(idb) /= idb) then
       q = 2.5e-7_wp
    end if
    epsz = 1.0_wp
    if (cfg%g > 0.0_wp) epsz = 1.0_wp + (st%u(b)**2 + st%w(b)**2) / (2.0_wp * cfg%g * cfg%h_swl)
    epsu = 0.0_wp
    if (un < 0.0_wp) epsu = min(40.0_wp * abs(un) / op%cs0, 1.0_wp)
    vnorm = 1.0_wp
    if (cfg%lattice == 2) vnorm = 0.5_wp
    fn = amp * (epsz + epsu) * (1.0_wp - q) / sqrt(q) * vnorm
    fx = 0.5_wp * (1.0_wp + cos(pi * abs(xi) / db)) * fn * nx
    fz = 0.5_wp * (1.0_wp + cos(pi * abs(xi) / db)) * fn * nz
    ! bed friction (docs/spec/bodies.md §friction): along b's tangent t_b = (n_z, -n_x)
    ka = body_of(st, ida)
    if (ka == 0) return
    chi = 1.0_wp - abs(xi) / db
    touch = (chi > 0.5_wp)
    fd = st%fb%friction(ka) * fn * st%mass(a)
    if (cfg%i_compat /= 1) fd = max(fd, 0.0_wp)
    tx = nz; tz = -nx
    upar = dux * tx + duz * tz
    if (upar == 0.0_wp .or. fd == 0.0_wp) return
    r = abs(upar) / (1.0e-4_wp * op%cs0)
    fs = abs(st%fb%nfx(ka) * tx + st%fb%nfz(ka) * tz)
    if (r < 1.0_wp) then
       phi = min(fd, fs)
    else if (r < 2.0_wp) then
       phi = min(fd, fs + (fd - fs) * (r - 1.0_wp))
    else
       phi = fd
    end if
    phi = -sign(1.0_wp, upar) * chi * phi
    ffx = phi * tx
    ffz = phi * tz
    fx = fx + ffx / st%mass(a)
    fz = fz + ffz / st%mass(a)
  end subroutine contact_force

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

  !> The Riemann problem of the fluid pair (i, j) (docs/spec/riemann.md §riemann):
  !> the left state is i, the right j, n = (x_j - x_i)/r. With MUSCL (op%tvd)
  !> the states are reconstructed from the lagged gradients gi, gj with the
  !> beta-minmod limiter; conservative (cons): rho_L = rho_i + s_rho, u_L = u_i +
  !> s_(rho u)/rho_L, E_L = E_i + s_E. Returns the sampled state (rho_a, u_a,
  !> w_a, en_a = total energy per volume), its pressure p_a, the pair-frame
  !> velocity v0 = (v_L + v_R)/2 and ok (false for a NaN state).
  pure subroutine pair_problem(op, cons, phii, phij, gi, gj, ui, wi, uj, wj, drx, drz, rr2, &
       rho_a, u_a, w_a, en_a, p_a, u0, w0, ok)
    type(pair_options), intent(in) :: op
    logical, intent(in) :: cons
    real(wp), intent(in) :: phii(4), phij(4), gi(8), gj(8), ui, wi, uj, wj, drx, drz, rr2
    real(wp), intent(out) :: rho_a, u_a, w_a, en_a, p_a, u0, w0
    logical, intent(out) :: ok
    real(wp) :: si(4), sj(4), dl(4), dr(4), rl, rr, ul, wl, ur, wr, el, er, r, nx, nz
    real(wp) :: unl, utl, unr, utr, un_a, ut_a, ustar, pstar, sl, sr
    integer :: v
    si = 0.0_wp; sj = 0.0_wp
    if (op%tvd) then
       ! slopes grad(phi).(x_j - x_i)/2 with x_j - x_i = -r_ij
       do v = 1, 4
          call beta_minmod(op%beta, -0.5_wp * (drx * gi(2 * v - 1) + drz * gi(2 * v)), &
               -0.5_wp * (drx * gj(2 * v - 1) + drz * gj(2 * v)), phij(v) - phii(v), si(v), sj(v))
       end do
    end if
    dl = phii + si
    dr = phij - sj
    if (cons) then
       rl = dl(1); rr = dr(1)
       ul = ui + si(2) / rl; wl = wi + si(3) / rl
       ur = uj - sj(2) / rr; wr = wj - sj(3) / rr
       el = dl(4); er = dr(4)
    else
       ul = dl(1); wl = dl(2); rl = dl(3)
       ur = dr(1); wr = dr(2); rr = dr(3)
       el = rl * (dl(4) + 0.5_wp * (ul * ul + wl * wl))
       er = rr * (dr(4) + 0.5_wp * (ur * ur + wr * wr))
    end if
    u0 = 0.5_wp * (ul + ur)
    w0 = 0.5_wp * (wl + wr)
    r = sqrt(rr2)
    nx = -drx / r; nz = -drz / r
    unl = ul * nx + wl * nz; utl = -ul * nz + wl * nx
    unr = ur * nx + wr * nz; utr = -ur * nz + wr * nx
    call hllc_solve(op%re, rl, unl, utl, el, rr, unr, utr, er, u0 * nx + w0 * nz, rho_a, un_a, ut_a, en_a, &
         p_a, ustar, pstar, sl, sr, ok)
    u_a = un_a * nx - ut_a * nz
    w_a = un_a * nz + ut_a * nx
  end subroutine pair_problem

  !> Non-conservative Riemann SPH (Parshikov; docs/spec/riemann.md §parshikov) over
  !> the fluid neighbours, with G_j = 2 V_j grad_i W: dv_i/dt -= (p_A/rho_i) G_j,
  !> drho_i/dt -= rho_i (v_A - v_i).G_j, de_i/dt -= (p_A/rho_i)(v_A - v_i).G_j;
  !> plus the laminar viscosity and SPS stress, XSPH, the velocity gradient and
  !> the MUSCL gradients sum_j V_j (phi_j - phi_i) grad_i W of `laminar_pairs`.
  subroutine nonconservative_pairs(op, i, m, jn, drx, drz, rr2, pw, frx, frz, inr, u, w, rho, mass, vol, &
       phi, tg, sxx, sxz, szz, sm)
    type(pair_options), intent(in) :: op
    integer, intent(in) :: i, m
    integer(jk), intent(in) :: jn(chunk)
    real(wp), intent(in) :: drx(chunk), drz(chunk), rr2(chunk), pw(chunk), frx(chunk), frz(chunk), inr(chunk)
    real(wp), intent(in) :: u(*), w(*), rho(*), mass(*), vol(*), phi(4, *), tg(8, *), sxx(*), sxz(*), szz(*)
    type(sums), intent(inout) :: sm
    integer :: k, j, v
    real(wp) :: ui, wi, rhoi, fix, fiz, dux, duz, dot, inv_r2e, rsum, rinv, mj, vj, gx, gz, pr
    real(wp) :: rho_a, u_a, w_a, en_a, p_a, u0, w0, lam, xsph, dv, sx, sz
    logical :: ok
    ui = u(i); wi = w(i); rhoi = rho(i)
    do k = 1, m
       if (inr(k) < 0.5_wp) cycle
       j = jn(k)
       fix = frx(k); fiz = frz(k)
       call pair_problem(op, .false., phi(:, i), phi(:, j), tg(:, i), tg(:, j), ui, wi, u(j), w(j), &
            drx(k), drz(k), rr2(k), rho_a, u_a, w_a, en_a, p_a, u0, w0, ok)
       if (.not. ok) p_a = ieee_value(p_a, ieee_quiet_nan)
       mj = mass(j); vj = vol(j)
       gx = 2.0_wp * vj * fix; gz = 2.0_wp * vj * fiz
       pr = p_a / rhoi
       dv = (u_a - ui) * gx + (w_a - wi) * gz
       sm%ax = sm%ax - pr * gx
       sm%az = sm%az - pr * gz
       sm%ar = sm%ar - rhoi * dv
       sm%ate = sm%ate - pr * dv
       dux = ui - u(j); duz = wi - w(j)
       rinv = 1.0_wp / ((rr2(k) + op%eta2) * (rhoi + rho(j)))
       inv_r2e = rinv * (rhoi + rho(j))
       rsum = rinv * (rr2(k) + op%eta2)
       dot = drx(k) * dux + drz(k) * duz
       sm%vmax = max(sm%vmax, dot * inv_r2e)
       ! Laminar viscosity (Lo & Shao 2002) and SPS stress (seed Eq. 10), as `laminar_pairs`
       lam = mj * 4.0_wp * op%nu * rsum * (drx(k) * fix + drz(k) * fiz) * inv_r2e
       sx = (sxx(i) + sxx(j)) * fix + (sxz(i) + sxz(j)) * fiz
       sz = (sxz(i) + sxz(j)) * fix + (szz(i) + szz(j)) * fiz
       sm%ax = sm%ax + lam * dux + mj * sx
       sm%az = sm%az + lam * duz + mj * sz
       xsph = 2.0_wp * pw(k) * rsum                           ! seed Eq. 7
       sm%uxs = sm%uxs - mj * dux * xsph
       sm%wxs = sm%wxs - mj * duz * xsph
       sm%wsum = sm%wsum + vj * pw(k)
       sm%gxx = sm%gxx - vj * dux * fix
       sm%gxz = sm%gxz - vj * dux * fiz
       sm%gzx = sm%gzx - vj * duz * fix
       sm%gzz = sm%gzz - vj * duz * fiz
       if (op%tvd) then
          do v = 1, 4
             sm%tg(2 * v - 1) = sm%tg(2 * v - 1) + vj * (phi(v, j) - phi(v, i)) * fix
             sm%tg(2 * v) = sm%tg(2 * v) + vj * (phi(v, j) - phi(v, i)) * fiz
          end do
       end if
    end do
  end subroutine nonconservative_pairs

  !> Conservative Riemann SPH (Vila; docs/spec/riemann.md §vila) over the
  !> fluid neighbours, G_j = 2 V_j grad_i W, sums to be multiplied by V_i
  !> (`conservative_rates`): a_M -= rho_A (v_A - v0).G_j; a_V -= V_j v_ij.grad_i W;
  !> a_Q -= p_A G_j + rho_A v_A ((v_A - v0).G_j) (the flux rho v (x) (v - v0) of the
  !> guide's Eq. 1.44d; with i_compat = 1 SPHysics' transpose rho_A (v_A - v0)(v_A.G_j));
  !> a_E -= E_A (v_A - v0).G_j + p_A v_A.G_j. The laminar viscosity is summed as an
  !> acceleration (lx, lz); XSPH, the velocity gradient and the MUSCL gradients as usual.
  subroutine conservative_pairs(op, i, m, jn, drx, drz, rr2, pw, frx, frz, inr, u, w, rho, mass, vol, &
       phi, tg, sm)
    type(pair_options), intent(in) :: op
    integer, intent(in) :: i, m
    integer(jk), intent(in) :: jn(chunk)
    real(wp), intent(in) :: drx(chunk), drz(chunk), rr2(chunk), pw(chunk), frx(chunk), frz(chunk), inr(chunk)
    real(wp), intent(in) :: u(*), w(*), rho(*), mass(*), vol(*), phi(4, *), tg(8, *)
    type(sums), intent(inout) :: sm
    integer :: k, j, v
    real(wp) :: ui, wi, rhoi, fix, fiz, dux, duz, dot, inv_r2e, rsum, rinv, mj, vj, gx, gz
    real(wp) :: rho_a, u_a, w_a, en_a, p_a, u0, w0, lam, xsph, dvg, vag
    logical :: ok
    ui = u(i); wi = w(i); rhoi = rho(i)
    do k = 1, m
       if (inr(k) < 0.5_wp) cycle
       j = jn(k)
       fix = frx(k); fiz = frz(k)
       call pair_problem(op, .true., phi(:, i), phi(:, j), tg(:, i), tg(:, j), ui, wi, u(j), w(j), &
            drx(k), drz(k), rr2(k), rho_a, u_a, w_a, en_a, p_a, u0, w0, ok)
       if (.not. ok) p_a = ieee_value(p_a, ieee_quiet_nan)
       mj = mass(j); vj = vol(j)
       gx = 2.0_wp * vj * fix; gz = 2.0_wp * vj * fiz
       dvg = (u_a - u0) * gx + (w_a - w0) * gz          ! (v_A - v0).G_j
       vag = u_a * gx + w_a * gz                        ! v_A.G_j
       dux = ui - u(j); duz = wi - w(j)
       sm%am = sm%am - rho_a * dvg
       sm%av = sm%av - vj * (dux * fix + duz * fiz)
       if (op%compat) then
          sm%ax = sm%ax - (p_a * gx + rho_a * (u_a - u0) * vag)
          sm%az = sm%az - (p_a * gz + rho_a * (w_a - w0) * vag)
       else
          sm%ax = sm%ax - (p_a * gx + rho_a * u_a * dvg)
          sm%az = sm%az - (p_a * gz + rho_a * w_a * dvg)
       end if
       sm%ate = sm%ate - (en_a * dvg + p_a * vag)
       rinv = 1.0_wp / ((rr2(k) + op%eta2) * (rhoi + rho(j)))
       inv_r2e = rinv * (rhoi + rho(j))
       rsum = rinv * (rr2(k) + op%eta2)
       dot = drx(k) * dux + drz(k) * duz
       sm%vmax = max(sm%vmax, dot * inv_r2e)
       lam = mj * 4.0_wp * op%nu * rsum * (drx(k) * fix + drz(k) * fiz) * inv_r2e
       sm%lx = sm%lx + lam * dux
       sm%lz = sm%lz + lam * duz
       xsph = 2.0_wp * pw(k) * rsum                           ! seed Eq. 7
       sm%uxs = sm%uxs - mj * dux * xsph
       sm%wxs = sm%wxs - mj * duz * xsph
       sm%wsum = sm%wsum + vj * pw(k)
       sm%gxx = sm%gxx - vj * dux * fix
       sm%gxz = sm%gxz - vj * dux * fiz
       sm%gzx = sm%gzx - vj * duz * fix
       sm%gzz = sm%gzz - vj * duz * fiz
       if (op%tvd) then
          do v = 1, 4
             sm%tg(2 * v - 1) = sm%tg(2 * v - 1) + vj * (phi(v, j) - phi(v, i)) * fix
             sm%tg(2 * v) = sm%tg(2 * v) + vj * (phi(v, j) - phi(v, i)) * fiz
          end do
       end if
    end do
  end subroutine conservative_pairs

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

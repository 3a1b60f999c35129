!> The floating-body part of the pair sums (docs/spec/bodies.md §bodies): the forces on a
!> floating particle, the boundary-boundary contact force with bed friction, and the compat
!> sweep of boundary pairs for the time step.
module sph_ac_floating
  use sph_kinds, only: wp, pi
  use sph_types, only: sph_config, sph_state, kind_fluid, kind_floating
  use sph_kernel, only: kernel_params
  use sph_neighbours, only: neighbour_list, chunk, jk, load_chunk
  use sph_boundary, only: bc_repulsive, repulsive_force
  use sph_pair_types, only: ac_work, pair_options, sums
  use sph_riemann, only: riemann_conservative
  implicit none
  private

  public :: floating_sums, boundary_pair_vmax

contains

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
                ffx = op%wall_factor * ffx; ffz = op%wall_factor * ffz
                lam = wk%vol(j) * op%visc_wall * (drx(k) * frx(k) + drz(k) * frz(k)) * inv_r2e
                ! conservative Riemann under i_compat = 1: the fluid gets no wall viscosity
                ! (sph_ac wall_pairs), so neither does the body (-M_j f only)
                if (compat .and. op%riemann == riemann_conservative) lam = 0.0_wp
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

end module sph_ac_floating

!> The Riemann-SPH part of the pair sums (docs/spec/riemann.md §riemann): the reconstructed
!> variables, the pair Riemann problem and the non-conservative and conservative pair loops.
module sph_ac_riemann
  use sph_kinds, only: wp
  use sph_types, only: sph_state, kind_fluid
  use sph_neighbours, only: chunk, jk
  use sph_riemann, only: riemann_conservative, riemann_nonconservative, beta_minmod, hllc_solve
  use sph_pair_types, only: ac_work, pair_options, sums
  use, intrinsic :: ieee_arithmetic, only: ieee_value, ieee_quiet_nan
  implicit none
  private

  public :: riemann_fields, conservative_rates, nonconservative_pairs, conservative_pairs

contains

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

end module sph_ac_riemann

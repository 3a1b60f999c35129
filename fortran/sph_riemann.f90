!> Riemann-solver SPH: the state arithmetic of one fluid pair
!> (docs/spec/riemann.md §riemann): the beta-minmod limiter of the MUSCL
!> reconstruction and the HLLC solver (Toro 2009, ch. 10) in the pair frame,
!> sampled at xi = v0.n. Implemented from the reference text; the pair sums
!> that use it live in sph_ac.
module sph_riemann
  use sph_kinds, only: wp
  use sph_eos, only: eos_point, eos_tait, eos_ideal_gas, eos_morris
  implicit none
  private

  integer, parameter, public :: riemann_none = 0
  integer, parameter, public :: riemann_conservative = 1      !< Vila
  integer, parameter, public :: riemann_nonconservative = 2   !< Parshikov

  !> The equation of state of the Riemann problems.
  type, public :: riemann_eos
     integer :: i_eos = eos_tait
     real(wp) :: b = 0.0_wp, rho0 = 1000.0_wp, gamma = 7.0_wp, cs0 = 0.0_wp
  end type riemann_eos

  public :: beta_minmod, hllc_solve

contains

  !> beta-minmod limiter of the MUSCL slopes (docs/spec/riemann.md §muscl): di, dj are the slopes
  !> grad(phi_i).(x_j - x_i)/2 and grad(phi_j).(x_j - x_i)/2, d = phi_j - phi_i;
  !> returns the increments si, sj with phi_L = phi_i + si, phi_R = phi_j - sj.
  pure subroutine beta_minmod(beta, di, dj, d, si, sj)
    real(wp), intent(in) :: beta, di, dj, d
    real(wp), intent(out) :: si, sj
    real(wp) :: s
    if (dj > 0.0_wp) then
       s = max(0.0_wp, min(beta * di, dj), min(di, beta * dj))
       if (s > d .and. s /= 0.0_wp) then
          if (di > dj) then
             si = 0.5_wp * d; sj = 0.0_wp
          else
             si = 0.0_wp; sj = 0.5_wp * d
          end if
          return
       end if
    else
       s = min(0.0_wp, max(beta * di, dj), max(di, beta * dj))
       if (s < d .and. s /= 0.0_wp) then
          if (di < dj) then
             si = 0.5_wp * d; sj = 0.0_wp
          else
             si = 0.0_wp; sj = 0.5_wp * d
          end if
          return
       end if
    end if
    si = s; sj = s
  end subroutine beta_minmod

  !> HLLC (Toro 2009 §10.4; docs/spec/riemann.md §hllc) for the pair-frame
  !> states K = L, R: density rho, normal and tangential velocity un, ut and
  !> total energy per volume en = rho (e + |v|^2/2). The star estimate is the
  !> two-rarefaction one for Tait and the acoustic one for Morris and the
  !> ideal gas; the sample is taken at xi. Returns the sampled state (rho_a,
  !> un_a, ut_a, en_a), its pressure p_a = EoS(rho_a, e_a) (not p*), and
  !> ustar, pstar, the wave speeds sl, sr. ok is false when no wave region
  !> holds xi (a NaN state).
  pure subroutine hllc_solve(re, rl, unl, utl, enl, rr, unr, utr, enr, xi, rho_a, un_a, ut_a, en_a, p_a, &
       ustar, pstar, sl, sr, ok)
    type(riemann_eos), intent(in) :: re
    real(wp), intent(in) :: rl, unl, utl, enl, rr, unr, utr, enr, xi
    real(wp), intent(out) :: rho_a, un_a, ut_a, en_a, p_a, ustar, pstar, sl, sr
    logical, intent(out) :: ok
    real(wp) :: pl, cl, pr, cr, el, er, cstar, rstar, zl, zr, ql, qr, ea
    el = enl / rl - 0.5_wp * (unl * unl + utl * utl)
    er = enr / rr - 0.5_wp * (unr * unr + utr * utr)
    call eos_point(re%i_eos, rl, el, re%b, re%rho0, re%gamma, re%cs0, pl, cl)
    call eos_point(re%i_eos, rr, er, re%b, re%rho0, re%gamma, re%cs0, pr, cr)
    if (re%i_eos == eos_tait) then
       ! Two-rarefaction estimate (Toro Eq. 9.36 with c = cs0 (rho/rho0)^3)
       ustar = 0.5_wp * (unl + unr) + (cl - cr) / (re%gamma - 1.0_wp)
       cstar = 0.5_wp * (cl + cr) + 0.25_wp * (re%gamma - 1.0_wp) * (unl - unr)
       rstar = re%rho0 * (cstar / re%cs0)**(1.0_wp / 3.0_wp)
       pstar = re%b * ((rstar / re%rho0)**nint(re%gamma) - 1.0_wp)
    else
       ! Acoustic (linearised) estimate
       zl = rl * cl; zr = rr * cr
       ustar = (zl * unl + zr * unr + pl - pr) / (zl + zr)
       pstar = (zl * pr + zr * pl - zl * zr * (unr - unl)) / (zl + zr)
       rstar = 0.0_wp
       if (re%i_eos == eos_morris) rstar = re%rho0 + pstar / (re%cs0 * re%cs0)
    end if
    ql = shock_factor(re, rl, pl, cl, pstar, rstar)
    qr = shock_factor(re, rr, pr, cr, pstar, rstar)
    sl = unl - cl * ql
    sr = unr + cr * qr
    ok = .true.
    if (sl > xi) then
       rho_a = rl; un_a = unl; ut_a = utl; en_a = enl
    else if (ustar >= xi) then
       call star_state(rl, unl, utl, enl, pl, sl, ustar, rho_a, un_a, ut_a, en_a)
    else if (sr >= xi) then
       call star_state(rr, unr, utr, enr, pr, sr, ustar, rho_a, un_a, ut_a, en_a)
    else if (sr < xi) then
       rho_a = rr; un_a = unr; ut_a = utr; en_a = enr
    else
       ok = .false.
       rho_a = rl; un_a = unl; ut_a = utl; en_a = enl
    end if
    ea = en_a / rho_a - 0.5_wp * (un_a * un_a + ut_a * ut_a)
    call eos_point(re%i_eos, rho_a, ea, re%b, re%rho0, re%gamma, re%cs0, p_a, cl)
    if (.not. (p_a == p_a .and. rho_a == rho_a)) ok = .false.
  end subroutine hllc_solve

  !> q_K of the wave speed S_K = u_K -/+ c_K q_K: 1 for a rarefaction (p* <= p_K),
  !> else the shock factor of the ideal gas or of water (docs/spec/riemann.md §riemann).
  pure real(wp) function shock_factor(re, rk, pk, ck, pstar, rstar) result(q)
    type(riemann_eos), intent(in) :: re
    real(wp), intent(in) :: rk, pk, ck, pstar, rstar
    real(wp) :: rsk
    q = 1.0_wp
    if (.not. (pstar > pk)) return
    if (re%i_eos == eos_ideal_gas) then
       rsk = rk * (pstar / pk)**(1.0_wp / re%gamma)
       q = sqrt((pk - pstar) / ((rk / rsk - 1.0_wp) * re%gamma * pk))
    else if (rk > rstar) then
       ! Tait and Morris: p* > p_K implies rho* > rho_K, so only rounding gets here
       q = sqrt((rstar / rk) * (pstar - pk) / (rk - rstar)) / ck
    end if
  end function shock_factor

  !> The HLLC star state of side K (Toro Eq. 10.39).
  pure subroutine star_state(rk, unk, utk, enk, pk, sk, ss, rho, un, ut, en)
    real(wp), intent(in) :: rk, unk, utk, enk, pk, sk, ss
    real(wp), intent(out) :: rho, un, ut, en
    rho = rk * (sk - unk) / (sk - ss)
    un = ss
    ut = utk
    en = rho * (enk / rk + (ss - unk) * (ss + pk / (rk * (sk - unk))))
  end subroutine star_state
end module sph_riemann

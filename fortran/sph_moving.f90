!> Prescribed motion of boundary particles: wavemaker paddles and gates
!> (SPHysics movingObjects / movingPaddle / movingGate;
!> docs/spec/motion.md §paddles, docs/spec/motion.md §gate). Positions are functions of time from the initial positions
!> xb0, zb0, so there is no drift from accumulated increments.
module sph_moving
  use sph_kinds, only: wp, pi
  use sph_types, only: sph_motion, sph_state
  implicit none
  private

  integer, parameter, public :: paddle_none = 0
  integer, parameter, public :: paddle_piston = 1
  integer, parameter, public :: paddle_flap = 2
  integer, parameter, public :: paddle_table = 3

  public :: move_boundaries, paddle_motion, has_motion
  public :: wedge_motion, has_wedge

contains

  pure logical function has_motion(mo)
    type(sph_motion), intent(in) :: mo
    has_motion = (mo%paddle_type /= paddle_none .and. mo%paddle_last >= mo%paddle_first) &
         .or. (mo%gate_last >= mo%gate_first .and. mo%gate_first > 0) .or. has_wedge(mo)
  end function has_motion

  pure logical function has_wedge(mo)
    type(sph_motion), intent(in) :: mo
    has_wedge = mo%wedge_first > 0 .and. mo%wedge_last >= mo%wedge_first .and. allocated(mo%wedge_t)
  end function has_wedge

  !> Displacement X(t) of the Raichlen wedge along x and its rate dX/dt
  !> (docs/spec/motion.md §wedge): linear interpolation in the table, X(t) =
  !> X_{k-1} + (t - t_{k-1}) / (t_k - t_{k-1}) (X_k - X_{k-1}) for t_{k-1} < t <= t_k;
  !> before the table X = X_1, after it X = X_last, with dX/dt = 0 there. The
  !> particles sit at x = x0 - X, z = z0 - X tan(beta) and move at u = -dX/dt,
  !> w = -tan(beta) dX/dt (SPHysics differences positions over dt instead).
  pure subroutine wedge_motion(mo, t, xw, uw)
    type(sph_motion), intent(in) :: mo
    real(wp), intent(in) :: t
    real(wp), intent(out) :: xw, uw
    integer :: n, k
    real(wp) :: rate
    n = size(mo%wedge_t)
    uw = 0.0_wp
    if (t <= mo%wedge_t(1)) then
       xw = mo%wedge_x(1)
    else if (t > mo%wedge_t(n)) then
       xw = mo%wedge_x(n)
    else
       k = 2
       do while (mo%wedge_t(k) < t)
          k = k + 1
       end do
       rate = (mo%wedge_x(k) - mo%wedge_x(k - 1)) / (mo%wedge_t(k) - mo%wedge_t(k - 1))
       xw = mo%wedge_x(k - 1) + (t - mo%wedge_t(k - 1)) * rate
       uw = rate
    end if
  end subroutine wedge_motion

  !> Paddle displacement from the initial position and its velocity at time
  !> t, for a particle at height z:
  !> piston (Nfreq = 1): X = A sin(wt), U = w A cos(wt), w = 2 pi / T;
  !> piston, Nfreq > 1: a tanh blend of the components, switching at the
  !>   mid-times between consecutive twinitial (width: a tenth of the
  !>   incoming period; SPHysics' blend formula is not reproduced);
  !> piston-flap (Schaffer et al. 1996): X = z_f S/2 (cos(wt) - 1),
  !>   U = -w z_f S/2 sin(wt), z_f = 1 + (z - d)/(d + l), d = paddle_SWL,
  !>   l = flap_length (the paddle starts at full extension);
  !> table: see `table_motion`.
  pure subroutine paddle_motion(mo, t, z, dxp, up)
    type(sph_motion), intent(in) :: mo
    real(wp), intent(in) :: t, z
    real(wp), intent(out) :: dxp, up
    real(wp) :: om, zf, wgt, dwgt, a, b
    integer :: n, k

    dxp = 0.0_wp; up = 0.0_wp
    select case (mo%paddle_type)
    case (paddle_piston)
       if (mo%nfreq == 1) then
          om = 2.0_wp * pi / mo%period(1)
          dxp = mo%amplitude(1) * sin(om * t)
          up = om * mo%amplitude(1) * cos(om * t)
       else
          do n = 1, mo%nfreq
             om = 2.0_wp * pi / mo%period(n)
             call window(n, wgt, dwgt)
             dxp = dxp + wgt * mo%amplitude(n) * sin(om * t)
             up = up + wgt * om * mo%amplitude(n) * cos(om * t) + dwgt * mo%amplitude(n) * sin(om * t)
          end do
       end if
    case (paddle_flap)
       om = 2.0_wp * pi / mo%period(1)
       zf = 1.0_wp + (z - mo%paddle_swl) / (mo%paddle_swl + mo%flap_length)
       dxp = zf * 0.5_wp * mo%stroke * (cos(om * t) - 1.0_wp)
       up = -om * zf * 0.5_wp * mo%stroke * sin(om * t)
    case (paddle_table)
       call table_motion(mo, t, dxp, up)
    end select
  contains
    pure subroutine window(m, wv, dwv)
      integer, intent(in) :: m
      real(wp), intent(out) :: wv, dwv
      real(wp) :: th_lo, th_hi, s_lo, s_hi, tau
      s_lo = -huge(1.0_wp); s_hi = huge(1.0_wp)
      if (m > 1) s_lo = 0.5_wp * (mo%twinitial(m - 1) + mo%twinitial(m))
      if (m < mo%nfreq) s_hi = 0.5_wp * (mo%twinitial(m) + mo%twinitial(m + 1))
      tau = 0.1_wp * mo%period(m)
      th_lo = 1.0_wp; th_hi = 1.0_wp
      if (m > 1) th_lo = tanh((t - s_lo) / tau)
      if (m < mo%nfreq) th_hi = tanh((s_hi - t) / tau)
      wv = 0.25_wp * (1.0_wp + th_lo) * (1.0_wp + th_hi)
      dwv = 0.0_wp
      if (m > 1) dwv = dwv + 0.25_wp * (1.0_wp - th_lo**2) / tau * (1.0_wp + th_hi)
      if (m < mo%nfreq) dwv = dwv - 0.25_wp * (1.0_wp + th_lo) * (1.0_wp - th_hi**2) / tau
    end subroutine window
  end subroutine paddle_motion

  !> Type-3 paddle: X = x(t) - x_1 and U = u(t), interpolated linearly in the
  !> (time, x, u) rows as SPHysics does (docs/spec/motion.md §paddles, docs/spec/formats.md §external): the
  !> table is taken as read, without sorting, and t is looked up in every
  !> interval (t_{k-1}, t_k]; when several hold t (a table whose times restart,
  !> as Case7's FocusWavePaddle.dat) the last one in the file is used, and an
  !> interval of equal times holds none. Where none holds t, SPHysics leaves the
  !> paddle where it was: before the first row at x_1, after the largest time
  !> where the table leaves it at that time; at rest (U = 0) in both cases.
  pure subroutine table_motion(mo, t, dxp, up)
    type(sph_motion), intent(in) :: mo
    real(wp), intent(in) :: t
    real(wp), intent(out) :: dxp, up
    integer :: n, k
    real(wp) :: tt, b
    dxp = 0.0_wp; up = 0.0_wp
    n = size(mo%table_t)
    if (n < 2) return
    k = last_interval(t)
    tt = t
    if (k == 0) then
       if (.not. (t > mo%table_t(1))) return
       tt = maxval(mo%table_t)
       k = last_interval(tt)
       if (k == 0) return
    end if
    b = (tt - mo%table_t(k - 1)) / (mo%table_t(k) - mo%table_t(k - 1))
    dxp = (1.0_wp - b) * mo%table_x(k - 1) + b * mo%table_x(k) - mo%table_x(1)
    if (k > 0 .and. tt == t) up = (1.0_wp - b) * mo%table_u(k - 1) + b * mo%table_u(k)
  contains
    !> The last row k >= 2 with t_{k-1} < tv <= t_k, or 0.
    pure integer function last_interval(tv) result(kl)
      real(wp), intent(in) :: tv
      integer :: m
      kl = 0
      do m = 2, n
         if (tv > mo%table_t(m - 1) .and. tv <= mo%table_t(m)) kl = m
      end do
    end function last_interval
  end subroutine table_motion

  !> Place the paddle, gate and wedge particles at time t (x, z, u, w).
  !> Gate: for t >= tgate it moves at (VX, VZ) from its initial position,
  !> rising no higher than gate_zmax.
  subroutine move_boundaries(mo, st, t)
    type(sph_motion), intent(in) :: mo
    type(sph_state), intent(inout) :: st
    real(wp), intent(in) :: t
    integer :: j, s
    real(wp) :: dxp, up, tg, xw, uw

    ! j runs over original indices (the motion is defined on them), s is the slot.
    if (mo%paddle_type /= paddle_none) then
       if (mo%paddle_type == paddle_table) call table_motion(mo, t, dxp, up)   ! the same for every z
       do j = max(mo%paddle_first, 1), min(mo%paddle_last, st%nb)
          s = st%slot(j)
          if (mo%paddle_type /= paddle_table) call paddle_motion(mo, t, st%zb0(j), dxp, up)
          st%x(s) = wrap_x(st, st%xb0(j) + dxp)
          st%u(s) = up
       end do
    end if
    if (mo%gate_first > 0) then
       tg = max(t - mo%gate_t0, 0.0_wp)
       do j = mo%gate_first, min(mo%gate_last, st%nb)
          s = st%slot(j)
          st%x(s) = wrap_x(st, st%xb0(j) + mo%gate_vx * tg)
          st%z(s) = min(st%zb0(j) + mo%gate_vz * tg, max(mo%gate_zmax, st%zb0(j)))
          if (t >= mo%gate_t0) then
             st%u(s) = mo%gate_vx
             st%w(s) = mo%gate_vz
             if (st%z(s) >= mo%gate_zmax .and. mo%gate_vz > 0.0_wp) st%w(s) = 0.0_wp
          else
             st%u(s) = 0.0_wp
             st%w(s) = 0.0_wp
          end if
       end do
    end if
    if (has_wedge(mo)) then
       call wedge_motion(mo, t, xw, uw)
       do j = mo%wedge_first, min(mo%wedge_last, st%nb)
          s = st%slot(j)
          st%x(s) = wrap_x(st, st%xb0(j) - xw)
          st%z(s) = st%zb0(j) - xw * mo%wedge_slope
          st%u(s) = -uw
          st%w(s) = -uw * mo%wedge_slope
       end do
    end if
  end subroutine move_boundaries

  !> x wrapped into the period [xmin, xmin + period) of an X-periodic domain.
  pure real(wp) function wrap_x(st, x) result(xw)
    type(sph_state), intent(in) :: st
    real(wp), intent(in) :: x
    xw = x
    if (st%x_period > 0.0_wp) xw = st%xmin_container + modulo(x - st%xmin_container, st%x_period)
  end function wrap_x
end module sph_moving

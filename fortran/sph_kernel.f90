!> The four SPHysics 2-D smoothing kernels (sphysics_reference.md §2.1).
!>
!> All have compact support 2h. `kernel_eval` returns W and grad_i W for the
!> pair vector r_ij = r_i - r_j. The variant is chosen once, at set-up.
module sph_kernel
  use sph_kinds, only: wp, pi
  implicit none
  private

  integer, parameter, public :: kernel_gaussian = 1
  integer, parameter, public :: kernel_quadratic = 2
  integer, parameter, public :: kernel_cubic = 3
  integer, parameter, public :: kernel_wendland = 5

  !> Kernel constants for one smoothing length.
  type, public :: kernel_params
     integer :: kind = kernel_quadratic
     real(wp) :: h = 0.0_wp
     real(wp) :: inv_h = 0.0_wp
     real(wp) :: a = 0.0_wp        !< normalisation alpha_D
     real(wp) :: adh = 0.0_wp      !< W(0), the self contribution of the filters
     logical :: tensile = .false.  !< tensile correction on (Gaussian, cubic)
     real(wp) :: inv_wdp = 0.0_wp  !< 1/W(dp) of the tensile correction
  end type kernel_params

  public :: kernel_setup, kernel_eval, kernel_is_valid, kernel_chunk

contains

  !> True when `i_kernel` names an SPHysics kernel.
  pure logical function kernel_is_valid(i_kernel)
    integer, intent(in) :: i_kernel
    kernel_is_valid = any(i_kernel == [kernel_gaussian, kernel_quadratic, kernel_cubic, kernel_wendland])
  end function kernel_is_valid

  !> Set the constants of kernel `i_kernel` for smoothing length `h`.
  pure subroutine kernel_setup(kp, i_kernel, h)
    type(kernel_params), intent(out) :: kp
    integer, intent(in) :: i_kernel
    real(wp), intent(in) :: h
    real(wp) :: wdp, gx, gz

    kp%kind = i_kernel
    kp%h = h
    kp%inv_h = 1.0_wp / h
    select case (i_kernel)
    case (kernel_gaussian)
       kp%a = 1.0_wp / (pi * h * h)                       ! a2 = 1/(pi h^2)
    case (kernel_quadratic)
       kp%a = 3.0_wp / (2.0_wp * pi * h * h)              ! seed Eq. 3: alpha_D = 3/(2 pi h^2)
    case (kernel_cubic)
       kp%a = 10.0_wp / (7.0_wp * pi * h * h)             ! a2 = 10/(7 pi h^2)
    case (kernel_wendland)
       kp%a = 7.0_wp / (4.0_wp * pi * h * h)              ! Awen = 7/(4 pi h^2) = 0.557/h^2
    case default
       kp%a = 0.0_wp
    end select
    kp%tensile = (i_kernel == kernel_gaussian .or. i_kernel == kernel_cubic)
    call kernel_eval(kp, 0.0_wp, 0.0_wp, 0.0_wp, kp%adh, gx, gz)
    kp%inv_wdp = 0.0_wp
    if (kp%tensile) then
       ! W at the reference spacing of the tensile correction (sphysics_reference.md §7):
       ! q^2 = 0.5 for the Gaussian, q = 1/1.5 for the cubic spline.
       if (i_kernel == kernel_gaussian) then
          call kernel_eval(kp, sqrt(0.5_wp) * h, 0.0_wp, 0.5_wp * h * h, wdp, gx, gz)
       else
          call kernel_eval(kp, h / 1.5_wp, 0.0_wp, (h / 1.5_wp)**2, wdp, gx, gz)
       end if
       kp%inv_wdp = 1.0_wp / wdp
    end if
  end subroutine kernel_setup

  !> W(r) and grad_i W for r_ij = (drx, drz), rr2 = |r_ij|^2 < 4h^2.
  !> The gradient is zero at r = 0.
  pure subroutine kernel_eval(kp, drx, drz, rr2, w, frx, frz)
    type(kernel_params), intent(in) :: kp
    real(wp), intent(in) :: drx, drz, rr2
    real(wp), intent(out) :: w, frx, frz
    real(wp) :: r, q, dwdr, fac, t

    r = sqrt(rr2)
    q = r * kp%inv_h
    if (q >= 2.0_wp) then
       w = 0.0_wp; frx = 0.0_wp; frz = 0.0_wp
       return
    end if
    select case (kp%kind)
    case (kernel_gaussian)
       ! W = a exp(-q^2), truncated at q = 2
       w = kp%a * exp(-q * q)
       dwdr = -2.0_wp * q * kp%inv_h * w
    case (kernel_quadratic)
       ! seed Eq. 3: W = alpha_D (q^2/4 - q + 1)
       w = kp%a * (0.25_wp * q * q - q + 1.0_wp)
       dwdr = kp%a * (0.5_wp * q - 1.0_wp) * kp%inv_h
    case (kernel_cubic)
       ! Monaghan & Lattanzio (1985) B-spline
       if (q <= 1.0_wp) then
          w = kp%a * (1.0_wp - 1.5_wp * q * q + 0.75_wp * q**3)
          dwdr = kp%a * (-3.0_wp * q + 2.25_wp * q * q) * kp%inv_h
       else
          t = 2.0_wp - q
          w = 0.25_wp * kp%a * t**3
          dwdr = -0.75_wp * kp%a * t * t * kp%inv_h
       end if
    case (kernel_wendland)
       ! Wendland (1995) C2: W = Awen (1 - q/2)^4 (2q + 1), dW/dq = -5 q (1 - q/2)^3
       t = 1.0_wp - 0.5_wp * q
       w = kp%a * t**4 * (2.0_wp * q + 1.0_wp)
       dwdr = -5.0_wp * kp%a * q * t**3 * kp%inv_h
    case default
       w = 0.0_wp; dwdr = 0.0_wp
    end select
    if (r > 0.0_wp) then
       fac = dwdr / r
       frx = fac * drx
       frz = fac * drz
    else
       frx = 0.0_wp; frz = 0.0_wp
    end if
  end subroutine kernel_eval
  !> W and the gradient factor F = (dW/dr)/r (grad_i W = F r_ij) of m pairs with
  !> squared distances rr2, one loop per kernel (the choice is made once per call,
  !> not per pair). Pairs outside the support (q >= 2) or coincident
  !> (rr2 < 1e-18 m2) get W = F = 0 and inr = 0 (inr = 1 otherwise), so that the
  !> sums over a neighbour list with a skin add exact zeros (the support test
  !> is SPHysics' r^2 < 4h^2 and q < 2). The arithmetic of
  !> each kernel is that of `kernel_eval`, operation for operation.
  pure subroutine kernel_chunk(kp, m, rr2, w, fac, inr)
    type(kernel_params), intent(in) :: kp
    integer, intent(in) :: m
    real(wp), intent(in) :: rr2(:)
    real(wp), intent(out) :: w(:), fac(:), inr(:)
    integer :: k
    real(wp) :: r, q, dwdr, t, ww, qq, a, ih, four_h2

    a = kp%a
    ih = kp%inv_h
    four_h2 = 4.0_wp * kp%h * kp%h
    select case (kp%kind)
    case (kernel_gaussian)
       !$omp simd private(r, q, ww, dwdr, qq)
       do k = 1, m
          r = sqrt(rr2(k))
          q = r * ih
          inr(k) = merge(1.0_wp, 0.0_wp, q < 2.0_wp .and. rr2(k) < four_h2 .and. rr2(k) >= 1.0e-18_wp)
          qq = min(q, 2.0_wp)
          ww = a * exp(-qq * qq)
          dwdr = -2.0_wp * qq * ih * ww
          w(k) = ww * inr(k)
          fac(k) = dwdr / max(r, tiny(1.0_wp)) * inr(k)
       end do
    case (kernel_quadratic)
       ! seed Eq. 3: W = alpha_D (q^2/4 - q + 1)
       !$omp simd private(r, q, dwdr, qq)
       do k = 1, m
          r = sqrt(rr2(k))
          q = r * ih
          inr(k) = merge(1.0_wp, 0.0_wp, q < 2.0_wp .and. rr2(k) < four_h2 .and. rr2(k) >= 1.0e-18_wp)
          qq = min(q, 2.0_wp)
          w(k) = a * (0.25_wp * qq * qq - qq + 1.0_wp) * inr(k)
          dwdr = a * (0.5_wp * qq - 1.0_wp) * ih
          fac(k) = dwdr / max(r, tiny(1.0_wp)) * inr(k)
       end do
    case (kernel_cubic)
       ! Monaghan & Lattanzio (1985) B-spline
       !$omp simd private(r, q, dwdr, t, ww, qq)
       do k = 1, m
          r = sqrt(rr2(k))
          q = r * ih
          inr(k) = merge(1.0_wp, 0.0_wp, q < 2.0_wp .and. rr2(k) < four_h2 .and. rr2(k) >= 1.0e-18_wp)
          qq = min(q, 2.0_wp)
          if (qq <= 1.0_wp) then
             ww = a * (1.0_wp - 1.5_wp * qq * qq + 0.75_wp * qq**3)
             dwdr = a * (-3.0_wp * qq + 2.25_wp * qq * qq) * ih
          else
             t = 2.0_wp - qq
             ww = 0.25_wp * a * t**3
             dwdr = -0.75_wp * a * t * t * ih
          end if
          w(k) = ww * inr(k)
          fac(k) = dwdr / max(r, tiny(1.0_wp)) * inr(k)
       end do
    case (kernel_wendland)
       ! Wendland (1995) C2: W = Awen (1 - q/2)^4 (2q + 1), dW/dq = -5 q (1 - q/2)^3
       !$omp simd private(r, q, dwdr, t, qq)
       do k = 1, m
          r = sqrt(rr2(k))
          q = r * ih
          inr(k) = merge(1.0_wp, 0.0_wp, q < 2.0_wp .and. rr2(k) < four_h2 .and. rr2(k) >= 1.0e-18_wp)
          qq = min(q, 2.0_wp)
          t = 1.0_wp - 0.5_wp * qq
          w(k) = a * t**4 * (2.0_wp * qq + 1.0_wp) * inr(k)
          dwdr = -5.0_wp * a * qq * t**3 * ih
          fac(k) = dwdr / max(r, tiny(1.0_wp)) * inr(k)
       end do
    case default
       w(1:m) = 0.0_wp; fac(1:m) = 0.0_wp; inr(1:m) = 0.0_wp
    end select
  end subroutine kernel_chunk
end module sph_kernel

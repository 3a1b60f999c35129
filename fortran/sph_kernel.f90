!> The four SPHysics 2-D smoothing kernels (docs/spec/numerics.md §kernels).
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

  public :: kernel_setup, kernel_eval, kernel_is_valid
  public :: wendland_pair, quadratic_pair, cubic_pair, gaussian_pair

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
       ! W at the reference spacing of the tensile correction (docs/spec/options.md §constants):
       ! q^2 = 0.5 for the Gaussian, q = 1/1.5 for the cubic spline.
       if (i_kernel == kernel_gaussian) then
          call kernel_eval(kp, sqrt(0.5_wp) * h, 0.0_wp, 0.5_wp * h * h, wdp, gx, gz)
       else
          call kernel_eval(kp, h / 1.5_wp, 0.0_wp, (h / 1.5_wp)**2, wdp, gx, gz)
       end if
       kp%inv_wdp = 1.0_wp / wdp
    end if
  end subroutine kernel_setup

  !> W(r) and grad_i W for r_ij = (drx, drz), rr2 = |r_ij|^2 (zero from q = 2 on;
  !> the gradient is zero at r = 0). The formulas are the kernel cores below,
  !> shared with the pair loops.
  pure subroutine kernel_eval(kp, drx, drz, rr2, w, frx, frz)
    type(kernel_params), intent(in) :: kp
    real(wp), intent(in) :: drx, drz, rr2
    real(wp), intent(out) :: w, frx, frz
    real(wp) :: r, fac

    r = sqrt(rr2)
    w = 0.0_wp; fac = 0.0_wp
    if (r * kp%inv_h < 2.0_wp) then
       select case (kp%kind)
       case (kernel_gaussian)
          call gaussian_core(r, kp%a, kp%inv_h, w, fac)
       case (kernel_quadratic)
          call quadratic_core(r, kp%a, kp%inv_h, w, fac)
       case (kernel_cubic)
          call cubic_core(r, kp%a, kp%inv_h, w, fac)
       case (kernel_wendland)
          call wendland_core(r, kp%a, kp%inv_h, w, fac)
       end select
    end if
    frx = fac * drx
    frz = fac * drz
  end subroutine kernel_eval

  !> The kernels at distance r (q = r/h clamped at 2): W and the gradient
  !> factor F = (dW/dr)/r, so that grad_i W = F r_ij. F is written without 1/r
  !> where the kernel allows (q/r = 1/h) and stays finite at r = 0.
  !> a = alpha_D, ih = 1/h.
  elemental subroutine wendland_core(r, a, ih, w, fac)
    real(wp), intent(in) :: r, a, ih
    real(wp), intent(out) :: w, fac
    real(wp) :: q, t, t3
    ! Wendland (1995) C2: W = Awen (1 - q/2)^4 (2q + 1), dW/dq = -5 q (1 - q/2)^3
    q = min(r * ih, 2.0_wp)
    t = 1.0_wp - 0.5_wp * q
    t3 = t * t * t
    w = a * t3 * t * (2.0_wp * q + 1.0_wp)
    fac = -5.0_wp * a * ih * ih * t3
  end subroutine wendland_core

  !> See `wendland_core`. Quadratic kernel, seed Eq. 3: W = alpha_D (q^2/4 - q + 1).
  elemental subroutine quadratic_core(r, a, ih, w, fac)
    real(wp), intent(in) :: r, a, ih
    real(wp), intent(out) :: w, fac
    real(wp) :: q
    q = min(r * ih, 2.0_wp)
    w = a * (0.25_wp * q * q - q + 1.0_wp)
    ! dW/dr / r = alpha_D (q/2 - 1) / (h r) = alpha_D (1/(2h^2) - 1/(h r))
    fac = a * ih * (0.5_wp * ih - 1.0_wp / max(r, 1.0e-9_wp))
  end subroutine quadratic_core

  !> See `wendland_core`. Cubic B-spline (Monaghan & Lattanzio 1985).
  elemental subroutine cubic_core(r, a, ih, w, fac)
    real(wp), intent(in) :: r, a, ih
    real(wp), intent(out) :: w, fac
    real(wp) :: q, t
    q = min(r * ih, 2.0_wp)
    t = 2.0_wp - q
    if (q <= 1.0_wp) then
       w = a * (1.0_wp - 1.5_wp * q * q + 0.75_wp * q * q * q)
       fac = a * ih * ih * (-3.0_wp + 2.25_wp * q)
    else
       w = 0.25_wp * a * t * t * t
       fac = -0.75_wp * a * t * t * ih / max(r, 1.0e-9_wp)
    end if
  end subroutine cubic_core

  !> See `wendland_core`. Gaussian W = a exp(-q^2), truncated at q = 2.
  elemental subroutine gaussian_core(r, a, ih, w, fac)
    real(wp), intent(in) :: r, a, ih
    real(wp), intent(out) :: w, fac
    real(wp) :: q
    q = min(r * ih, 2.0_wp)
    w = a * exp(-q * q)
    ! dW/dr / r = -2 q/h W / r = -2 W / h^2
    fac = -2.0_wp * ih * ih * w
  end subroutine gaussian_core

  !> One pair of a neighbour list with squared distance rr2: the kernel core,
  !> masked. Pairs outside the support (r^2 >= 4h^2 or q >= 2) or coincident
  !> (rr2 < 1e-18 m2) get W = F = 0 and inr = 0 (inr = 1 otherwise), so that
  !> the sums over a list with a skin add exact zeros (the support test is
  !> SPHysics' r^2 < 4h^2 and q < 2). four_h2 = 4h^2. One routine per kernel,
  !> inlined into the pair loops of sph_neighbours (one loop per kernel).
  elemental subroutine wendland_pair(rr2, a, ih, four_h2, w, fac, inr)
    real(wp), intent(in) :: rr2, a, ih, four_h2
    real(wp), intent(out) :: w, fac, inr
    real(wp) :: r
    r = sqrt(rr2)
    inr = support_mask(r * ih, rr2, four_h2)
    call wendland_core(r, a, ih, w, fac)
    w = w * inr; fac = fac * inr
  end subroutine wendland_pair

  !> See `wendland_pair`.
  elemental subroutine quadratic_pair(rr2, a, ih, four_h2, w, fac, inr)
    real(wp), intent(in) :: rr2, a, ih, four_h2
    real(wp), intent(out) :: w, fac, inr
    real(wp) :: r
    r = sqrt(rr2)
    inr = support_mask(r * ih, rr2, four_h2)
    call quadratic_core(r, a, ih, w, fac)
    w = w * inr; fac = fac * inr
  end subroutine quadratic_pair

  !> See `wendland_pair`.
  elemental subroutine cubic_pair(rr2, a, ih, four_h2, w, fac, inr)
    real(wp), intent(in) :: rr2, a, ih, four_h2
    real(wp), intent(out) :: w, fac, inr
    real(wp) :: r
    r = sqrt(rr2)
    inr = support_mask(r * ih, rr2, four_h2)
    call cubic_core(r, a, ih, w, fac)
    w = w * inr; fac = fac * inr
  end subroutine cubic_pair

  !> See `wendland_pair`.
  elemental subroutine gaussian_pair(rr2, a, ih, four_h2, w, fac, inr)
    real(wp), intent(in) :: rr2, a, ih, four_h2
    real(wp), intent(out) :: w, fac, inr
    real(wp) :: r
    r = sqrt(rr2)
    inr = support_mask(r * ih, rr2, four_h2)
    call gaussian_core(r, a, ih, w, fac)
    w = w * inr; fac = fac * inr
  end subroutine gaussian_pair

  !> 1 inside the support and not coincident, 0 otherwise.
  elemental real(wp) function support_mask(q, rr2, four_h2) result(inr)
    real(wp), intent(in) :: q, rr2, four_h2
    inr = merge(1.0_wp, 0.0_wp, q < 2.0_wp .and. rr2 < four_h2 .and. rr2 >= 1.0e-18_wp)
  end function support_mask
end module sph_kernel

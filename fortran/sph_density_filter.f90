!> Density filters (SPHysics densityFilter_*; docs/spec/numerics.md §filters).
!> Both act over fluid-fluid pairs only: the fluid part of the neighbour list.
module sph_density_filter
  use sph_kinds, only: wp
  use sph_types, only: sph_state, kind_fluid
  use sph_kernel, only: kernel_params
  use sph_neighbours, only: neighbour_list, chunk, jk, load_chunk
  use sph_ac, only: ac_work
  implicit none
  private

  integer, parameter, public :: filter_none = 0
  integer, parameter, public :: filter_shepard = 1
  integer, parameter, public :: filter_mls = 2

  public :: shepard_filter, mls_filter

contains

  !> Shepard filter, seed Eq. 13:
  !> rho_i = (sum_j m_j W_ij + W(0) m_i) / (sum_j (m_j/rho_j) W_ij + W(0) m_i/rho_i).
  !> `wk` must hold the volumes of the current state; `rho_new` is a work
  !> array of at least np entries.
  subroutine shepard_filter(st, kp, nl, wk, rho_new)
    type(sph_state), intent(inout) :: st
    type(kernel_params), intent(in) :: kp
    type(neighbour_list), intent(in) :: nl
    type(ac_work), intent(in) :: wk
    real(wp), intent(inout) :: rho_new(:)
    integer(jk) :: jn(chunk)
    real(wp) :: drx(chunk), drz(chunk), rr2(chunk), pw(chunk), frx(chunk), frz(chunk), inr(chunk)
    integer :: i, k, k0, kend, m
    integer(jk) :: j
    real(wp) :: num, den

    !$omp parallel do schedule(dynamic, 64) private(jn, drx, drz, rr2, pw, frx, frz, inr) &
    !$omp private(k, k0, kend, m, j, num, den)
    do i = 1, st%np
       rho_new(i) = st%rho(i)
       if (st%kind(i) /= kind_fluid .or. st%iflag(i) == 0) cycle
       num = kp%adh * st%mass(i)
       den = kp%adh * wk%vol(i)
       kend = nl%first(i) + nl%nfl(i) - 1
       do k0 = nl%first(i), kend, chunk
          m = min(chunk, kend - k0 + 1)
          call load_chunk(nl, kp, st%x, st%z, i, k0, m, jn, drx, drz, rr2, pw, frx, frz, inr)
          !$omp simd private(j) reduction(+:num, den)
          do k = 1, m
             j = jn(k)
             num = num + st%mass(j) * pw(k)
             den = den + wk%vol(j) * pw(k)
          end do
       end do
       rho_new(i) = num / den
    end do
    !$omp end parallel do
    st%rho(1:st%np) = rho_new(1:st%np)
  end subroutine shepard_filter

  !> First-order moving-least-squares filter (Colagrossi & Landrini 2003):
  !> A = sum_j V_j W_ij b b^T + W(0) V_i e1 e1^T with b = (1, x_i - x_j, z_i - z_j),
  !> beta = A^-1 e1 (beta = (1/A11, 0, 0) if A is singular), and
  !> rho_i = sum_j m_j (beta0 + beta1 dx + beta2 dz) W_ij + beta0 W(0) m_i.
  !> Reproduces a linear density field exactly in the interior.
  subroutine mls_filter(st, kp, nl, wk, rho_new)
    type(sph_state), intent(inout) :: st
    type(kernel_params), intent(in) :: kp
    type(neighbour_list), intent(in) :: nl
    type(ac_work), intent(in) :: wk
    real(wp), intent(inout) :: rho_new(:)
    integer(jk) :: jn(chunk)
    real(wp) :: drx(chunk), drz(chunk), rr2(chunk), pw(chunk), frx(chunk), frz(chunk), inr(chunk)
    integer :: i, k, k0, kend, m, pass
    integer(jk) :: j
    real(wp) :: v, a(3, 3), beta(3), num, a11, a12, a13, a22, a23, a33

    !$omp parallel do schedule(dynamic, 64) private(jn, drx, drz, rr2, pw, frx, frz, inr) &
    !$omp private(k, k0, kend, m, j, pass, v, a, beta, num) &
    !$omp private(a11, a12, a13, a22, a23, a33)
    do i = 1, st%np
       rho_new(i) = st%rho(i)
       if (st%kind(i) /= kind_fluid .or. st%iflag(i) == 0) cycle
       kend = nl%first(i) + nl%nfl(i) - 1
       a11 = kp%adh * wk%vol(i); a12 = 0.0_wp; a13 = 0.0_wp; a22 = 0.0_wp; a23 = 0.0_wp; a33 = 0.0_wp
       num = 0.0_wp
       ! pass 1 assembles A, pass 2 sums the corrected kernel
       do pass = 1, 2
          if (pass == 2) then
             a = reshape([a11, a12, a13, a12, a22, a23, a13, a23, a33], [3, 3])
             call first_column_of_inverse(a, beta)
             num = beta(1) * kp%adh * st%mass(i)
          end if
          do k0 = nl%first(i), kend, chunk
             m = min(chunk, kend - k0 + 1)
             call load_chunk(nl, kp, st%x, st%z, i, k0, m, jn, drx, drz, rr2, pw, frx, frz, inr)
             if (pass == 1) then
                do k = 1, m
                   v = wk%vol(jn(k)) * pw(k)
                   a11 = a11 + v
                   a12 = a12 + v * drx(k)
                   a13 = a13 + v * drz(k)
                   a22 = a22 + v * drx(k) * drx(k)
                   a23 = a23 + v * drx(k) * drz(k)
                   a33 = a33 + v * drz(k) * drz(k)
                end do
             else
                do k = 1, m
                   j = jn(k)
                   num = num + st%mass(j) * (beta(1) + beta(2) * drx(k) + beta(3) * drz(k)) * pw(k)
                end do
             end if
          end do
       end do
       rho_new(i) = num
    end do
    !$omp end parallel do
    st%rho(1:st%np) = rho_new(1:st%np)
  end subroutine mls_filter

  !> beta = A^-1 e1 for a symmetric 3x3 A (cofactors); (1/A11, 0, 0) if singular.
  pure subroutine first_column_of_inverse(a, beta)
    real(wp), intent(in) :: a(3, 3)
    real(wp), intent(out) :: beta(3)
    real(wp) :: c11, c21, c31, det, scale
    c11 = a(2, 2) * a(3, 3) - a(2, 3) * a(3, 2)
    c21 = -(a(2, 1) * a(3, 3) - a(2, 3) * a(3, 1))
    c31 = a(2, 1) * a(3, 2) - a(2, 2) * a(3, 1)
    det = a(1, 1) * c11 + a(1, 2) * c21 + a(1, 3) * c31
    scale = abs(a(1, 1)) * max(abs(a(2, 2)), tiny(1.0_wp)) * max(abs(a(3, 3)), tiny(1.0_wp))
    if (abs(det) > 1.0e-8_wp * scale) then
       beta = [c11, c21, c31] / det
    else
       beta = [1.0_wp / a(1, 1), 0.0_wp, 0.0_wp]
    end if
  end subroutine first_column_of_inverse
end module sph_density_filter

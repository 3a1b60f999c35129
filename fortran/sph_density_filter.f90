!> Density filters (SPHysics densityFilter_*; sphysics_reference.md §2.9).
!> Both act over fluid-fluid pairs only.
module sph_density_filter
  use sph_kinds, only: wp
  use sph_types, only: sph_state
  use sph_kernel, only: kernel_params, kernel_eval
  use sph_divide, only: cell_list, neighbour_cells
  use sph_ac, only: ac_work, neighbour_dx
  implicit none
  private

  integer, parameter, public :: filter_none = 0
  integer, parameter, public :: filter_shepard = 1
  integer, parameter, public :: filter_mls = 2

  public :: shepard_filter, mls_filter

contains

  !> Shepard filter, seed Eq. 13:
  !> rho_i = (sum_j m_j W_ij + W(0) m_i) / (sum_j (m_j/rho_j) W_ij + W(0) m_i/rho_i).
  !> `cl` and `wk` must hold the current positions and fields (gather_sorted).
  !> `rho_new` is a work array of at least cl%n entries.
  subroutine shepard_filter(st, kp, cl, wk, rho_new)
    type(sph_state), intent(inout) :: st
    type(kernel_params), intent(in) :: kp
    type(cell_list), intent(in) :: cl
    type(ac_work), intent(in) :: wk
    real(wp), intent(inout) :: rho_new(:)
    integer :: si, sj, k, c, ncells, cells(9)
    real(wp) :: four_h2, num, den, drx, drz, rr2, wab, frx, frz

    four_h2 = 4.0_wp * kp%h * kp%h
    !$omp parallel do schedule(dynamic, 256) default(none) shared(cl, wk, kp, four_h2, rho_new) &
    !$omp private(si, sj, k, c, ncells, cells, num, den, drx, drz, rr2, wab, frx, frz)
    do si = 1, cl%n
       if (wk%bnd(si)) cycle
       num = kp%adh * wk%ms(si)
       den = kp%adh * wk%vols(si)
       call neighbour_cells(cl, si, cells, ncells)
       do k = 1, ncells
          c = cells(k)
          do sj = cl%cell_start(c), cl%cell_start(c + 1) - 1
             if (sj == si .or. wk%bnd(sj)) cycle
             drx = neighbour_dx(cl, cl%xs(si) - cl%xs(sj))
             drz = cl%zs(si) - cl%zs(sj)
             rr2 = drx * drx + drz * drz
             if (rr2 >= four_h2) cycle
             call kernel_eval(kp, drx, drz, rr2, wab, frx, frz)
             num = num + wk%ms(sj) * wab
             den = den + wk%vols(sj) * wab
          end do
       end do
       rho_new(si) = num / den
    end do
    !$omp end parallel do
    call scatter(st, cl, wk, rho_new)
  end subroutine shepard_filter

  !> First-order moving-least-squares filter (Colagrossi & Landrini 2003):
  !> A = sum_j V_j W_ij b b^T + W(0) V_i e1 e1^T with b = (1, x_i - x_j, z_i - z_j),
  !> beta = A^-1 e1 (beta = (1/A11, 0, 0) if A is singular), and
  !> rho_i = sum_j m_j (beta0 + beta1 dx + beta2 dz) W_ij + beta0 W(0) m_i.
  !> Reproduces a linear density field exactly in the interior.
  subroutine mls_filter(st, kp, cl, wk, rho_new)
    type(sph_state), intent(inout) :: st
    type(kernel_params), intent(in) :: kp
    type(cell_list), intent(in) :: cl
    type(ac_work), intent(in) :: wk
    real(wp), intent(inout) :: rho_new(:)
    integer :: si, sj, k, c, pass, ncells, cells(9)
    real(wp) :: four_h2, drx, drz, rr2, wab, frx, frz, v, a(3, 3), beta(3), num

    four_h2 = 4.0_wp * kp%h * kp%h
    !$omp parallel do schedule(dynamic, 256) default(none) shared(cl, wk, kp, four_h2, rho_new) &
    !$omp private(si, sj, k, c, pass, ncells, cells, drx, drz, rr2, wab, frx, frz, v, a, beta, num)
    do si = 1, cl%n
       if (wk%bnd(si)) cycle
       a = 0.0_wp
       a(1, 1) = kp%adh * wk%vols(si)
       num = 0.0_wp
       ! pass 1 assembles A, pass 2 sums the corrected kernel
       do pass = 1, 2
          if (pass == 2) then
             call first_column_of_inverse(a, beta)
             num = beta(1) * kp%adh * wk%ms(si)
          end if
          call neighbour_cells(cl, si, cells, ncells)
          do k = 1, ncells
             c = cells(k)
             do sj = cl%cell_start(c), cl%cell_start(c + 1) - 1
                if (sj == si .or. wk%bnd(sj)) cycle
                drx = neighbour_dx(cl, cl%xs(si) - cl%xs(sj))
                drz = cl%zs(si) - cl%zs(sj)
                rr2 = drx * drx + drz * drz
                if (rr2 >= four_h2) cycle
                call kernel_eval(kp, drx, drz, rr2, wab, frx, frz)
                if (pass == 1) then
                   v = wk%vols(sj) * wab
                   a(1, 1) = a(1, 1) + v
                   a(1, 2) = a(1, 2) + v * drx
                   a(1, 3) = a(1, 3) + v * drz
                   a(2, 2) = a(2, 2) + v * drx * drx
                   a(2, 3) = a(2, 3) + v * drx * drz
                   a(3, 3) = a(3, 3) + v * drz * drz
                else
                   num = num + wk%ms(sj) * (beta(1) + beta(2) * drx + beta(3) * drz) * wab
                end if
             end do
          end do
          if (pass == 1) then
             a(2, 1) = a(1, 2); a(3, 1) = a(1, 3); a(3, 2) = a(2, 3)
          end if
       end do
       rho_new(si) = num
    end do
    !$omp end parallel do
    call scatter(st, cl, wk, rho_new)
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

  subroutine scatter(st, cl, wk, rho_new)
    type(sph_state), intent(inout) :: st
    type(cell_list), intent(in) :: cl
    type(ac_work), intent(in) :: wk
    real(wp), intent(in) :: rho_new(:)
    integer :: si
    do si = 1, cl%n
       if (.not. wk%bnd(si)) st%rho(cl%order(si)) = rho_new(si)
    end do
  end subroutine scatter

end module sph_density_filter

!> Density filters (SPHysics densityFilter_*; sphysics_reference.md §2.9).
module sph_density_filter
  use sph_kinds, only: wp
  use sph_types, only: sph_state
  use sph_kernel, only: kernel_params, kernel_eval
  use sph_divide, only: cell_list
  use sph_ac, only: ac_work
  implicit none
  private

  integer, parameter, public :: filter_none = 0
  integer, parameter, public :: filter_shepard = 1

  public :: shepard_filter

contains

  !> Shepard filter, seed Eq. 13, over fluid-fluid pairs only:
  !> rho_i = (sum_j m_j W_ij + W(0) m_i) / (sum_j (m_j/rho_j) W_ij + W(0) m_i/rho_i).
  !> `cl` and `wk` must hold the current positions and fields (gather_sorted).
  !> `rho_new` is a work array of at least cl%n entries.
  subroutine shepard_filter(st, kp, cl, wk, rho_new)
    type(sph_state), intent(inout) :: st
    type(kernel_params), intent(in) :: kp
    type(cell_list), intent(in) :: cl
    type(ac_work), intent(in) :: wk
    real(wp), intent(inout) :: rho_new(:)
    integer :: si, sj, jx, jz, c
    real(wp) :: four_h2, xi, zi, num, den, drx, drz, rr2, wab, frx, frz

    four_h2 = 4.0_wp * kp%h * kp%h
    !$omp parallel do schedule(dynamic, 256) default(none) shared(cl, wk, kp, four_h2, rho_new) &
    !$omp private(si, sj, jx, jz, c, xi, zi, num, den, drx, drz, rr2, wab, frx, frz)
    do si = 1, cl%n
       if (wk%bnd(si)) cycle
       xi = cl%xs(si); zi = cl%zs(si)
       num = kp%adh * wk%ms(si)
       den = kp%adh * wk%ms(si) / wk%rhos(si)
       do jz = max(cl%pcz(si) - 1, 1), min(cl%pcz(si) + 1, cl%ncz)
          do jx = max(cl%pcx(si) - 1, 1), min(cl%pcx(si) + 1, cl%ncx)
             c = jx + (jz - 1) * cl%ncx
             do sj = cl%cell_start(c), cl%cell_start(c + 1) - 1
                if (sj == si .or. wk%bnd(sj)) cycle
                drx = xi - cl%xs(sj)
                drz = zi - cl%zs(sj)
                rr2 = drx * drx + drz * drz
                if (rr2 >= four_h2) cycle
                call kernel_eval(kp, drx, drz, rr2, wab, frx, frz)
                num = num + wk%ms(sj) * wab
                den = den + wk%ms(sj) / wk%rhos(sj) * wab
             end do
          end do
       end do
       rho_new(si) = num / den
    end do
    !$omp end parallel do
    do si = 1, cl%n
       if (.not. wk%bnd(si)) st%rho(cl%order(si)) = rho_new(si)
    end do
  end subroutine shepard_filter
end module sph_density_filter

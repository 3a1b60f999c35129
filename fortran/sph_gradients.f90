!> Gradient operators outside the main pair loop: the kernel gradient
!> correction matrices (KGC; Bonet & Lok 1999, SPHysics pre_self_KGC /
!> pre_celij_KGC) and the velocity gradient and vorticity (seed Eq. 14).
module sph_gradients
  use sph_kinds, only: wp
  use sph_types, only: sph_config, sph_state
  use sph_kernel, only: kernel_params, kernel_eval
  use sph_divide, only: cell_list, neighbour_cells
  use sph_ac, only: ac_work, neighbour_dx
  use sph_boundary, only: bc_repulsive
  implicit none
  private
  public :: kgc_matrices, velocity_gradients

contains

  !> For each fluid particle, L = G^-1 with G_ba = sum_j V_j (r_j - r_i)_a dW_ij/dx_b,
  !> so that sum_j V_j (f_j - f_i) L grad W = grad f exactly for linear f.
  !> L = I where G is ill-conditioned (|det G| <= 0.01 or |G_xx|, |G_zz| <= 0.25;
  !> sphysics_reference.md §2.5) and for boundary particles. Neighbours are all
  !> particles, except boundary particles under the repulsive BC. Writes
  !> st%l11.. and their sorted copies in wk.
  subroutine kgc_matrices(cfg, st, kp, cl, wk)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(kernel_params), intent(in) :: kp
    type(cell_list), intent(in) :: cl
    type(ac_work), intent(inout) :: wk
    integer :: si, sj, k, c, i, ncells, cells(9)
    real(wp) :: four_h2, drx, drz, rr2, wab, frx, frz, vj, gxx, gxz, gzx, gzz, det
    logical :: skip_bnd

    four_h2 = 4.0_wp * kp%h * kp%h
    skip_bnd = (cfg%ibc == bc_repulsive)
    !$omp parallel do schedule(dynamic, 256) default(none) shared(cl, wk, st, kp, four_h2, skip_bnd) &
    !$omp private(si, sj, k, c, i, ncells, cells, drx, drz, rr2, wab, frx, frz, vj, gxx, gxz, gzx, gzz, det)
    do si = 1, cl%n
       i = cl%order(si)
       wk%l11(si) = 1.0_wp; wk%l12(si) = 0.0_wp; wk%l21(si) = 0.0_wp; wk%l22(si) = 1.0_wp
       if (wk%bnd(si)) then
          st%l11(i) = 1.0_wp; st%l12(i) = 0.0_wp; st%l21(i) = 0.0_wp; st%l22(i) = 1.0_wp
          cycle
       end if
       gxx = 0.0_wp; gxz = 0.0_wp; gzx = 0.0_wp; gzz = 0.0_wp
       call neighbour_cells(cl, si, cells, ncells)
       do k = 1, ncells
          c = cells(k)
          do sj = cl%cell_start(c), cl%cell_start(c + 1) - 1
             if (sj == si) cycle
             if (skip_bnd .and. wk%bnd(sj)) cycle
             drx = neighbour_dx(cl, cl%xs(si) - cl%xs(sj))
             drz = cl%zs(si) - cl%zs(sj)
             rr2 = drx * drx + drz * drz
             if (rr2 >= four_h2 .or. rr2 < 1.0e-18_wp) cycle
             call kernel_eval(kp, drx, drz, rr2, wab, frx, frz)
             vj = wk%vols(sj)
             ! G_ba = sum V_j (r_j - r_i)_a dW/dx_b, with r_j - r_i = -(drx, drz)
             gxx = gxx - vj * drx * frx
             gxz = gxz - vj * drz * frx      ! b = x, a = z
             gzx = gzx - vj * drx * frz      ! b = z, a = x
             gzz = gzz - vj * drz * frz
          end do
       end do
       det = gxx * gzz - gxz * gzx
       if (abs(det) > 0.01_wp .and. abs(gxx) > 0.25_wp .and. abs(gzz) > 0.25_wp) then
          wk%l11(si) = gzz / det
          wk%l12(si) = -gxz / det
          wk%l21(si) = -gzx / det
          wk%l22(si) = gxx / det
       end if
       st%l11(i) = wk%l11(si); st%l12(i) = wk%l12(si); st%l21(i) = wk%l21(si); st%l22(i) = wk%l22(si)
    end do
    !$omp end parallel do
  end subroutine kgc_matrices

  !> Velocity gradient d u_a / d x_b = sum_j V_j (u_j - u_i)_a (L_i grad W)_b
  !> of every active fluid particle (L = I unless KGC), and the vorticity
  !> omega = dw/dx - du/dz (seed Eq. 14); zero for boundary particles.
  !> Neighbours as in the pair loop (no boundary particles for iBC = 1).
  subroutine velocity_gradients(cfg, st, kp, cl, wk)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(kernel_params), intent(in) :: kp
    type(cell_list), intent(in) :: cl
    type(ac_work), intent(in) :: wk
    integer :: si, sj, k, c, i, ncells, cells(9)
    real(wp) :: four_h2, drx, drz, rr2, wab, frx, frz, f1, f2, vj, dux, duz, gxx, gxz, gzx, gzz
    logical :: skip_bnd, kgc

    four_h2 = 4.0_wp * kp%h * kp%h
    skip_bnd = (cfg%ibc == bc_repulsive)
    kgc = (cfg%i_kernel_correction == 2)
    st%vort = 0.0_wp
    !$omp parallel do schedule(dynamic, 256) default(none) shared(cl, wk, st, kp, four_h2, skip_bnd, kgc) &
    !$omp private(si, sj, k, c, i, ncells, cells, drx, drz, rr2, wab, frx, frz, f1, f2, vj, dux, duz) &
    !$omp private(gxx, gxz, gzx, gzz)
    do si = 1, cl%n
       if (wk%bnd(si)) cycle
       i = cl%order(si)
       gxx = 0.0_wp; gxz = 0.0_wp; gzx = 0.0_wp; gzz = 0.0_wp
       call neighbour_cells(cl, si, cells, ncells)
       do k = 1, ncells
          c = cells(k)
          do sj = cl%cell_start(c), cl%cell_start(c + 1) - 1
             if (sj == si) cycle
             if (skip_bnd .and. wk%bnd(sj)) cycle
             drx = neighbour_dx(cl, cl%xs(si) - cl%xs(sj))
             drz = cl%zs(si) - cl%zs(sj)
             rr2 = drx * drx + drz * drz
             if (rr2 >= four_h2 .or. rr2 < 1.0e-18_wp) cycle
             call kernel_eval(kp, drx, drz, rr2, wab, frx, frz)
             if (kgc) then
                f1 = wk%l11(si) * frx + wk%l12(si) * frz
                f2 = wk%l21(si) * frx + wk%l22(si) * frz
                frx = f1; frz = f2
             end if
             vj = wk%vols(sj)
             dux = wk%us(sj) - wk%us(si)
             duz = wk%ws(sj) - wk%ws(si)
             gxx = gxx + vj * dux * frx
             gxz = gxz + vj * dux * frz
             gzx = gzx + vj * duz * frx
             gzz = gzz + vj * duz * frz
          end do
       end do
       st%dudx(i) = gxx; st%dudz(i) = gxz; st%dwdx(i) = gzx; st%dwdz(i) = gzz
       st%vort(i) = gzx - gxz
    end do
    !$omp end parallel do
  end subroutine velocity_gradients

end module sph_gradients

!> Gradient operators outside the rates: the kernel gradient correction
!> matrices (KGC; Bonet & Lok 1999, SPHysics pre_self_KGC / pre_celij_KGC) and
!> the velocity gradient and vorticity (seed Eq. 14). Both sum over the SPH
!> neighbours of the neighbour list: fluid and, under DBC, boundary particles.
module sph_gradients
  use sph_kinds, only: wp
  use sph_types, only: sph_config, sph_state, kind_fluid
  use sph_kernel, only: kernel_params
  use sph_neighbours, only: neighbour_list, chunk, jk, load_chunk
  use sph_boundary, only: bc_repulsive
  use sph_ac, only: ac_work, kc_gradient
  implicit none
  private
  public :: kgc_matrices, velocity_gradients, sph_end

contains

  !> Last list entry of the SPH neighbours of slot i (also the range of sph_shift's sums).
  pure integer function sph_end(cfg, nl, i)
    type(sph_config), intent(in) :: cfg
    type(neighbour_list), intent(in) :: nl
    integer, intent(in) :: i
    if (cfg%ibc == bc_repulsive) then
       sph_end = nl%first(i) + nl%nfl(i) - 1
    else
       sph_end = nl%first(i + 1) - 1
    end if
  end function sph_end

  !> For each fluid particle, L = G^-1 with G_ba = sum_j V_j (r_j - r_i)_a dW_ij/dx_b,
  !> so that sum_j V_j (f_j - f_i) L grad W = grad f exactly for linear f.
  !> L = I where G is ill-conditioned (|det G| <= 0.01 or |G_xx|, |G_zz| <= 0.25;
  !> docs/spec/numerics.md §corrections), for boundary and for inactive particles.
  subroutine kgc_matrices(cfg, st, kp, nl, wk)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(kernel_params), intent(in) :: kp
    type(neighbour_list), intent(in) :: nl
    type(ac_work), intent(in) :: wk
    integer(jk) :: jn(chunk)
    real(wp) :: drx(chunk), drz(chunk), rr2(chunk), pw(chunk), frx(chunk), frz(chunk), inr(chunk)
    integer :: i, k, k0, kend, m
    integer(jk) :: j
    real(wp) :: vj, gxx, gxz, gzx, gzz, det

    !$omp parallel do schedule(dynamic, 64) private(jn, drx, drz, rr2, pw, frx, frz, inr) &
    !$omp private(k, k0, kend, m, j, vj, gxx, gxz, gzx, gzz, det)
    do i = 1, st%np
       st%l11(i) = 1.0_wp; st%l12(i) = 0.0_wp; st%l21(i) = 0.0_wp; st%l22(i) = 1.0_wp
       if (st%kind(i) /= kind_fluid .or. st%iflag(i) == 0) cycle
       gxx = 0.0_wp; gxz = 0.0_wp; gzx = 0.0_wp; gzz = 0.0_wp
       kend = sph_end(cfg, nl, i)
       do k0 = nl%first(i), kend, chunk
          m = min(chunk, kend - k0 + 1)
          call load_chunk(nl, kp, st%x, st%z, i, k0, m, jn, drx, drz, rr2, pw, frx, frz, inr)
          !$omp simd private(j, vj) reduction(+:gxx, gxz, gzx, gzz)
          do k = 1, m
             j = jn(k)
             vj = wk%vol(j)
             ! G_ba = sum V_j (r_j - r_i)_a dW/dx_b, with r_j - r_i = -(drx, drz)
             gxx = gxx - vj * drx(k) * frx(k)
             gxz = gxz - vj * drz(k) * frx(k)      ! b = x, a = z
             gzx = gzx - vj * drx(k) * frz(k)      ! b = z, a = x
             gzz = gzz - vj * drz(k) * frz(k)
          end do
       end do
       det = gxx * gzz - gxz * gzx
       if (abs(det) > 0.01_wp .and. abs(gxx) > 0.25_wp .and. abs(gzz) > 0.25_wp) then
          st%l11(i) = gzz / det
          st%l12(i) = -gxz / det
          st%l21(i) = -gzx / det
          st%l22(i) = gxx / det
       end if
    end do
    !$omp end parallel do
  end subroutine kgc_matrices

  !> Velocity gradient d u_a / d x_b = sum_j V_j (u_j - u_i)_a (L_i grad W)_b
  !> of every active fluid particle (L = I unless KGC), and the vorticity
  !> omega = dw/dx - du/dz (seed Eq. 14); zero for boundary particles.
  subroutine velocity_gradients(cfg, st, kp, nl, wk)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(kernel_params), intent(in) :: kp
    type(neighbour_list), intent(in) :: nl
    type(ac_work), intent(in) :: wk
    integer(jk) :: jn(chunk)
    real(wp) :: drx(chunk), drz(chunk), rr2(chunk), pw(chunk), frx(chunk), frz(chunk), inr(chunk)
    integer :: i, k, k0, kend, m
    integer(jk) :: j
    real(wp) :: vj, dux, duz, fx, fz, gxx, gxz, gzx, gzz, l11, l12, l21, l22
    logical :: kgc

    kgc = (cfg%i_kernel_correction == kc_gradient)
    !$omp parallel do schedule(dynamic, 64) private(jn, drx, drz, rr2, pw, frx, frz, inr) &
    !$omp private(k, k0, kend, m, j, vj, dux, duz, fx, fz) &
    !$omp private(gxx, gxz, gzx, gzz, l11, l12, l21, l22)
    do i = 1, st%np
       gxx = 0.0_wp; gxz = 0.0_wp; gzx = 0.0_wp; gzz = 0.0_wp
       if (st%kind(i) == kind_fluid .and. st%iflag(i) /= 0) then
          l11 = 1.0_wp; l12 = 0.0_wp; l21 = 0.0_wp; l22 = 1.0_wp
          if (kgc) then
             l11 = st%l11(i); l12 = st%l12(i); l21 = st%l21(i); l22 = st%l22(i)
          end if
          kend = sph_end(cfg, nl, i)
          do k0 = nl%first(i), kend, chunk
             m = min(chunk, kend - k0 + 1)
             call load_chunk(nl, kp, st%x, st%z, i, k0, m, jn, drx, drz, rr2, pw, frx, frz, inr)
             !$omp simd private(j, vj, dux, duz, fx, fz) reduction(+:gxx, gxz, gzx, gzz)
             do k = 1, m
                j = jn(k)
                fx = l11 * frx(k) + l12 * frz(k)
                fz = l21 * frx(k) + l22 * frz(k)
                vj = wk%vol(j)
                dux = st%u(j) - st%u(i)
                duz = st%w(j) - st%w(i)
                gxx = gxx + vj * dux * fx
                gxz = gxz + vj * dux * fz
                gzx = gzx + vj * duz * fx
                gzz = gzz + vj * duz * fz
             end do
          end do
       end if
       st%dudx(i) = gxx; st%dudz(i) = gxz; st%dwdx(i) = gzx; st%dwdz(i) = gzz
       st%vort(i) = gzx - gxz
    end do
    !$omp end parallel do
  end subroutine velocity_gradients
end module sph_gradients

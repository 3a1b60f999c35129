!> Dynamic Smagorinsky SPS model (issue 16 item 4): the improvement the seed paper's
!> authors propose for the breaking zone (seed, conclusions: "a dynamic Smagorinsky-type
!> model, based on Germano's identity (Germano et al. 1991, Lilly 1992)"). The static
!> model is sph_viscosity::sps_stress (seed Eq. 10-12, docs/spec/numerics.md §pairs);
!> this one replaces its constant C_s^2 by a coefficient C computed at every evaluation
!> from the resolved velocity, and otherwise writes the same stress:
!>
!>   nu_t = C dl^2 |S|, dl = sqrt(dx^2 + dz^2)/2 (the static model's length, so that C
!>   compares directly with C_s^2 = 0.0144), and the isotropic (Blin) part scaled by
!>   C / C_s^2 (Yoshizawa's model ties C_I to C_s^2, so that part vanishes with nu_t).
!>
!> The test filter is the run's SPH kernel W(r, h) over the fluid neighbours of the list
!> (r < 2h), Shepard-normalised, the particle itself included with W(0):
!>   f^_i = (V_i W(0) f_i + sum_j V_j W_ij f_j) / (V_i W(0) + sum_j V_j W_ij).
!> Its width is taken from its second moment: a filter of per-direction variance s^2 has
!> the width of a box filter of the same variance, Delta_t^2 = 12 s^2 (quadratic kernel:
!> s^2 = 0.4 h^2, Delta_t = 2.19 h, i.e. the "test filter at 2h"). s^2 is the discrete
!> moment of particle i's own weights, so the ratio follows a truncated support at the
!> free surface. The grid filter is the particle spacing Delta_g^2 = dx dz (the seed's
!> "inter-particle spacing"), and the two compose like Gaussian filters (Lund 1997):
!>   alpha^2 = (Delta^ / Delta_g)^2 = 1 + Delta_t^2 / Delta_g^2  (= 9.1 at h = 1.30 dx).
!>
!> Germano's identity with Smagorinsky closures at both levels, tau_d = -2 C dl^2 |S| S_d
!> and T_d = -2 C dl^2 alpha^2 |S^| S^_d, gives for the Leonard stress
!>   L_ab = (u_a u_b)^ - u^_a u^_b = C M_ab,  M_ab = 2 dl^2 ((|S| S_ab)^ - alpha^2 |S^| S^_ab),
!> fitted on the 2-D deviatoric parts (the isotropic parts go to the pressure and the Blin
!> term) by Lilly's least squares, with numerator and denominator averaged over the test
!> filter's neighbourhood (the same kernel weights; Lilly 1992, Ghosal et al. 1995):
!>   C_i = <L_d : M_d>_i / <M_d : M_d>_i,  A_d : B_d = (A_xx - A_zz)(B_xx - B_zz)/2 + 2 A_xz B_xz.
!> Two passes over the list (gather only: every sum belongs to its own particle and is
!> summed in list order, so the result does not depend on the thread count).
module sph_sps_dynamic
  use sph_kinds, only: wp
  use sph_types, only: sph_config, sph_state, kind_fluid
  use sph_kernel, only: kernel_params
  use sph_neighbours, only: neighbour_list, chunk, jk, load_chunk
  use sph_divide, only: ensure_real
  use sph_ac, only: ac_work
  use sph_viscosity, only: sps_cs, sps_ci
  implicit none
  private

  !> i_sps: the SPS model of i_viscos = 3.
  integer, parameter, public :: sps_static = 0     !< constant C_s = 0.12 (seed Eq. 10-12)
  integer, parameter, public :: sps_dynamic = 1    !< Germano-Lilly dynamic coefficient

  !> Upper cap of C: (2 C_s)^2 = 0.0576, four times the static C_s^2 (C_s,dyn <= 0.24).
  !> Where <M_d:M_d> is small (a nearly laminar neighbourhood) the ratio is ill-conditioned
  !> and single particles would get spikes of eddy viscosity; 0.24 is above Lilly's
  !> inertial-range value C_s = 0.17 and above the averaged dynamic values reported for
  !> shear flows (0.1-0.2), so the cap acts on such spikes only.
  real(wp), parameter, public :: sps_cd_max = 4.0_wp * sps_cs * sps_cs
  !> <M_d:M_d> below (laminar_tol 2 dl^2 alpha^2 <|grad u|^2>)^2 is round-off of a flow
  !> without strain (a rigid rotation has |grad u| /= 0 but S = 0): C = 0 there.
  real(wp), parameter :: laminar_tol = 1.0e-6_wp

  !> Work arrays (slot order), grown only: |S|, L_d:M_d, M_d:M_d and the round-off scale.
  type, public :: sps_dynamic_work
     real(wp), allocatable :: smag(:), lm(:), mm(:), sc(:)
  end type sps_dynamic_work

  public :: sps_dynamic_stress

contains

  !> The dynamic coefficient st%sps_cdyn and the SPS stress tau/rho^2 of every active
  !> fluid particle from the velocity gradient of the last evaluation (zero for the others).
  subroutine sps_dynamic_stress(cfg, st, kp, nl, wk, dw)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(kernel_params), intent(in) :: kp
    type(neighbour_list), intent(in) :: nl
    type(ac_work), intent(in) :: wk
    type(sps_dynamic_work), intent(inout) :: dw
    integer(jk) :: jn(chunk)
    real(wp) :: drx(chunk), drz(chunk), rr2(chunk), pw(chunk), frx(chunk), frz(chunk), inr(chunk)
    integer :: i, k, k0, kend, m
    integer(jk) :: j
    real(wp) :: dl2, dg2, sxx, szz, sxz, smag, v0, vw, inv, g2
    real(wp) :: sw, s2, fu, fw, fuu, fuw, fww, fsxx, fszz, fsxz, fpxx, fpzz, fpxz, fg2
    real(wp) :: uh, wh, lxx, lxz, lzz, alpha2, shat, mxx, mzz, mxz, ld, md, ui, wi, du, dv
    real(wp) :: num, den, scl, cd, nut, div, blin

    dl2 = 0.25_wp * (cfg%dx**2 + cfg%dz**2)
    dg2 = cfg%dx * cfg%dz
    call ensure_real(dw%smag, st%np); call ensure_real(dw%lm, st%np)
    call ensure_real(dw%mm, st%np); call ensure_real(dw%sc, st%np)

    !$omp parallel do schedule(static) private(sxx, szz, sxz)
    do i = 1, st%np
       sxx = st%dudx(i); szz = st%dwdz(i); sxz = 0.5_wp * (st%dudz(i) + st%dwdx(i))
       dw%smag(i) = sqrt(2.0_wp * (sxx * sxx + szz * szz + 2.0_wp * sxz * sxz))
    end do
    !$omp end parallel do

    ! Pass 1: test-filtered velocity, products, strain and |S| S; L_d:M_d and M_d:M_d.
    !$omp parallel do schedule(dynamic, 64) private(jn, drx, drz, rr2, pw, frx, frz, inr) &
    !$omp private(k, k0, kend, m, j, v0, vw, inv, g2, sw, s2, fu, fw, fuu, fuw, fww) &
    !$omp private(fsxx, fszz, fsxz, fpxx, fpzz, fpxz, fg2, sxx, szz, sxz, smag) &
    !$omp private(uh, wh, lxx, lxz, lzz, alpha2, shat, mxx, mzz, mxz, ld, md, ui, wi, du, dv)
    do i = 1, st%np
       dw%lm(i) = 0.0_wp; dw%mm(i) = 0.0_wp; dw%sc(i) = 0.0_wp
       if (st%kind(i) /= kind_fluid .or. st%iflag(i) == 0) cycle
       v0 = kp%adh * wk%vol(i)
       sxx = st%dudx(i); szz = st%dwdz(i); sxz = 0.5_wp * (st%dudz(i) + st%dwdx(i))
       smag = dw%smag(i)
       g2 = st%dudx(i)**2 + st%dudz(i)**2 + st%dwdx(i)**2 + st%dwdz(i)**2
       ! the velocities relative to u_i (the particle's own term is 0): L is the same
       ! (Galilean invariance) without the cancellation of (u u)^ - u^ u^ at large |u|
       sw = v0; s2 = 0.0_wp
       fu = 0.0_wp; fw = 0.0_wp; fuu = 0.0_wp; fuw = 0.0_wp; fww = 0.0_wp
       ui = st%u(i); wi = st%w(i)
       fsxx = v0 * sxx; fszz = v0 * szz; fsxz = v0 * sxz
       fpxx = v0 * smag * sxx; fpzz = v0 * smag * szz; fpxz = v0 * smag * sxz
       fg2 = v0 * g2
       kend = nl%first(i) + nl%nfl(i) - 1
       do k0 = nl%first(i), kend, chunk
          m = min(chunk, kend - k0 + 1)
          call load_chunk(nl, kp, st%x, st%z, i, k0, m, jn, drx, drz, rr2, pw, frx, frz, inr)
          !$omp simd private(j, vw, sxx, szz, sxz, smag, g2, du, dv) &
          !$omp reduction(+:sw, s2, fu, fw, fuu, fuw, fww, fsxx, fszz, fsxz, fpxx, fpzz, fpxz, fg2)
          do k = 1, m
             j = jn(k)
             vw = wk%vol(j) * pw(k)
             sxx = st%dudx(j); szz = st%dwdz(j); sxz = 0.5_wp * (st%dudz(j) + st%dwdx(j))
             smag = dw%smag(j)
             g2 = st%dudx(j)**2 + st%dudz(j)**2 + st%dwdx(j)**2 + st%dwdz(j)**2
             sw = sw + vw
             s2 = s2 + vw * rr2(k)
             du = st%u(j) - ui; dv = st%w(j) - wi
             fu = fu + vw * du; fw = fw + vw * dv
             fuu = fuu + vw * du * du
             fuw = fuw + vw * du * dv
             fww = fww + vw * dv * dv
             fsxx = fsxx + vw * sxx; fszz = fszz + vw * szz; fsxz = fsxz + vw * sxz
             fpxx = fpxx + vw * smag * sxx; fpzz = fpzz + vw * smag * szz; fpxz = fpxz + vw * smag * sxz
             fg2 = fg2 + vw * g2
          end do
       end do
       inv = 1.0_wp / sw
       uh = fu * inv; wh = fw * inv
       ! Leonard stress of the test filter
       lxx = fuu * inv - uh * uh; lxz = fuw * inv - uh * wh; lzz = fww * inv - wh * wh
       ! width ratio from the filter's per-direction second moment s^2 = <r^2>/2
       alpha2 = 1.0_wp + 12.0_wp * (0.5_wp * s2 * inv) / dg2
       sxx = fsxx * inv; szz = fszz * inv; sxz = fsxz * inv
       shat = sqrt(2.0_wp * (sxx * sxx + szz * szz + 2.0_wp * sxz * sxz))
       mxx = 2.0_wp * dl2 * (fpxx * inv - alpha2 * shat * sxx)
       mzz = 2.0_wp * dl2 * (fpzz * inv - alpha2 * shat * szz)
       mxz = 2.0_wp * dl2 * (fpxz * inv - alpha2 * shat * sxz)
       ld = lxx - lzz; md = mxx - mzz
       dw%lm(i) = 0.5_wp * ld * md + 2.0_wp * lxz * mxz
       dw%mm(i) = 0.5_wp * md * md + 2.0_wp * mxz * mxz
       dw%sc(i) = (laminar_tol * 2.0_wp * dl2 * alpha2 * fg2 * inv)**2
    end do
    !$omp end parallel do

    ! Pass 2: C = <L_d:M_d> / <M_d:M_d> over the same neighbourhood, clipped, and the stress.
    !$omp parallel do schedule(dynamic, 64) private(jn, drx, drz, rr2, pw, frx, frz, inr) &
    !$omp private(k, k0, kend, m, j, v0, vw, num, den, scl, cd, sxx, szz, sxz, smag, nut, div, blin)
    do i = 1, st%np
       st%sps_cdyn(i) = 0.0_wp
       st%sps_xx(i) = 0.0_wp; st%sps_xz(i) = 0.0_wp; st%sps_zz(i) = 0.0_wp
       if (st%kind(i) /= kind_fluid .or. st%iflag(i) == 0) cycle
       v0 = kp%adh * wk%vol(i)
       num = v0 * dw%lm(i); den = v0 * dw%mm(i); scl = v0 * dw%sc(i)
       kend = nl%first(i) + nl%nfl(i) - 1
       do k0 = nl%first(i), kend, chunk
          m = min(chunk, kend - k0 + 1)
          call load_chunk(nl, kp, st%x, st%z, i, k0, m, jn, drx, drz, rr2, pw, frx, frz, inr)
          !$omp simd private(j, vw) reduction(+:num, den, scl)
          do k = 1, m
             j = jn(k)
             vw = wk%vol(j) * pw(k)
             num = num + vw * dw%lm(j)
             den = den + vw * dw%mm(j)
             scl = scl + vw * dw%sc(j)
          end do
       end do
       cd = 0.0_wp
       if (den > scl) cd = num / den
       ! Clipping: C < 0 is a negative eddy viscosity (backscatter). The explicit SPH
       ! scheme has no other mechanism that would remove the energy it then feeds into
       ! the particle-scale velocity noise, and the averaged Germano-Lilly C is not
       ! guaranteed positive (Germano et al. 1991, Lilly 1992): C < 0 is set to 0, so the
       ! SPS term only dissipates. The cap removes spikes where <M_d:M_d> is small.
       cd = min(max(cd, 0.0_wp), sps_cd_max)
       st%sps_cdyn(i) = cd
       sxx = st%dudx(i); szz = st%dwdz(i); sxz = 0.5_wp * (st%dudz(i) + st%dwdx(i))
       smag = dw%smag(i)
       nut = cd * dl2 * smag
       div = sxx + szz
       blin = 2.0_wp / 3.0_wp * sps_ci * (cd / (sps_cs * sps_cs)) * dl2 * smag * smag
       st%sps_xx(i) = (2.0_wp * nut * (sxx - div / 3.0_wp) - blin) / st%rho(i)
       st%sps_zz(i) = (2.0_wp * nut * (szz - div / 3.0_wp) - blin) / st%rho(i)
       st%sps_xz(i) = 2.0_wp * nut * sxz / st%rho(i)
    end do
    !$omp end parallel do
  end subroutine sps_dynamic_stress
end module sph_sps_dynamic

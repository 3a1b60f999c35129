!> Rates of change: the SPH pair loop (SPHysics ac / celij / self).
!>
!> For every active particle i the loop gathers the contributions of all
!> neighbours j within 2h from the 3 x 3 surrounding cells. Each i writes only
!> its own rates, so the OpenMP loop has no data races and needs no atomics;
!> every pair is evaluated from both sides (twice the kernel calls of a
!> half-stencil sweep, in exchange for no reduction arrays).
!> Boundary-boundary pairs are never computed (sphysics_reference.md §1.4).
module sph_ac
  use sph_kinds, only: wp
  use sph_types, only: sph_config, sph_state
  use sph_kernel, only: kernel_params, kernel_eval
  use sph_divide, only: cell_list, cell_column
  use sph_boundary, only: bc_repulsive, repulsive_force
  implicit none
  private

  integer, parameter, public :: visc_artificial = 1
  integer, parameter, public :: visc_laminar = 2
  integer, parameter, public :: visc_laminar_sps = 3
  integer, parameter, public :: kc_none = 0
  integer, parameter, public :: kc_shepard = 1
  integer, parameter, public :: kc_gradient = 2

  !> Field copies in cell-sorted order (cache locality in the pair loop).
  type, public :: ac_work
     real(wp), allocatable :: us(:), ws(:), rhos(:), ps(:), prs(:), ms(:), vols(:), css(:), rs(:)
     real(wp), allocatable :: sxx(:), sxz(:), szz(:)       !< SPS tau/rho^2
     real(wp), allocatable :: l11(:), l12(:), l21(:), l22(:)  !< KGC matrices
     logical, allocatable :: bnd(:)
  end type ac_work

  public :: ac_rates, gather_sorted, neighbour_dx

contains

  !> Minimum-image x separation on a periodic cell list.
  pure real(wp) function neighbour_dx(cl, dx) result(d)
    type(cell_list), intent(in) :: cl
    real(wp), intent(in) :: dx
    d = dx
    if (cl%periodic) then
       if (d > 0.5_wp * cl%lx) then
          d = d - cl%lx
       else if (d < -0.5_wp * cl%lx) then
          d = d + cl%lx
       end if
    end if
  end function neighbour_dx

  !> Copy the fields of the particles in `cl` into sorted order.
  subroutine gather_sorted(st, cl, wk)
    type(sph_state), intent(in) :: st
    type(cell_list), intent(in) :: cl
    type(ac_work), intent(inout) :: wk
    integer :: s, i, n
    real(wp) :: pr, r2

    n = cl%n
    if (.not. allocated(wk%us)) call alloc(0)
    if (size(wk%us) < n) call alloc(n)
    !$omp parallel do schedule(static) private(i, pr, r2)
    do s = 1, n
       i = cl%order(s)
       wk%us(s) = st%u(i)
       wk%ws(s) = st%w(i)
       wk%rhos(s) = st%rho(i)
       wk%ps(s) = st%p(i)
       wk%ms(s) = st%mass(i)
       wk%vols(s) = st%mass(i) / st%rho(i)
       wk%css(s) = st%cs(i)
       wk%bnd(s) = (i <= st%nb)
       pr = st%p(i)
       r2 = st%rho(i) * st%rho(i)
       wk%prs(s) = pr / r2
       ! Tensile-correction coefficient R (Monaghan 2000; sphysics_reference.md §2.2)
       if (pr > 0.0_wp) then
          wk%rs(s) = 0.01_wp * pr / r2
       else
          wk%rs(s) = 0.2_wp * abs(pr) / r2
       end if
       wk%sxx(s) = st%sps_xx(i); wk%sxz(s) = st%sps_xz(i); wk%szz(s) = st%sps_zz(i)
       wk%l11(s) = st%l11(i); wk%l12(s) = st%l12(i); wk%l21(s) = st%l21(i); wk%l22(s) = st%l22(i)
    end do
    !$omp end parallel do
  contains
    subroutine alloc(m)
      integer, intent(in) :: m
      if (allocated(wk%us)) deallocate (wk%us, wk%ws, wk%rhos, wk%ps, wk%prs, wk%ms, wk%vols, wk%css, &
           wk%rs, wk%sxx, wk%sxz, wk%szz, wk%l11, wk%l12, wk%l21, wk%l22, wk%bnd)
      allocate (wk%us(m), wk%ws(m), wk%rhos(m), wk%ps(m), wk%prs(m), wk%ms(m), wk%vols(m), wk%css(m), &
           wk%rs(m), wk%sxx(m), wk%sxz(m), wk%szz(m), wk%l11(m), wk%l12(m), wk%l21(m), wk%l22(m), wk%bnd(m))
    end subroutine alloc
  end subroutine gather_sorted

  !> Pair-loop rates for every particle in the cell list (gravity excluded):
  !> continuity (seed Eq. 4); momentum (Eq. 5) with artificial viscosity
  !> (Eq. 6), laminar viscosity (Lo & Shao 2002) and the SPS stress (Eq.
  !> 10-12, lagged by one evaluation), the tensile correction (Monaghan 2000)
  !> for the kernels that need it; XSPH (Eq. 7), with the Shepard
  !> normalisation for KC; thermal energy; the repulsive wall force for
  !> iBC = 1; and the velocity gradient (with KGC if selected). Also sets
  !> st%visc_dt = max r.v / (r^2 + eta^2).
  subroutine ac_rates(cfg, st, kp, cl, wk)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(kernel_params), intent(in) :: kp
    type(cell_list), intent(in) :: cl
    type(ac_work), intent(in) :: wk
    integer :: si, sj, i, j, jz, jxx, jx, c
    real(wp) :: four_h2, eta2, alpha, nu, h, vmax
    real(wp) :: xi, zi, ui, wi, rhoi, pri, ci, ri, voli, sxxi, sxzi, szzi
    real(wp) :: ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz
    real(wp) :: drx, drz, rr2, wab, frx, frz, f1, f2, dux, duz, dot, vgrad, mj, rhoj, inv_r2e
    real(wp) :: pterm, pvisc, mu, lam, ften, fx, fz
    logical :: bi, bj, artificial, laminar, sps, repulsive, kgc, kc

    four_h2 = 4.0_wp * kp%h * kp%h
    h = kp%h
    eta2 = 0.01_wp * h * h              ! eta^2 = 0.01 h^2 (seed Eq. 6)
    artificial = (cfg%i_viscos == visc_artificial)
    laminar = (cfg%i_viscos == visc_laminar .or. cfg%i_viscos == visc_laminar_sps)
    sps = (cfg%i_viscos == visc_laminar_sps)
    repulsive = (cfg%ibc == bc_repulsive)
    kgc = (cfg%i_kernel_correction == kc_gradient)
    kc = (cfg%i_kernel_correction == kc_shepard)
    alpha = 0.0_wp; nu = 0.0_wp
    if (artificial) alpha = cfg%viscos_val
    if (laminar) nu = cfg%viscos_val
    vmax = 0.0_wp

    !$omp parallel do schedule(dynamic, 256) default(none) &
    !$omp shared(cfg, st, kp, cl, wk, four_h2, h, eta2, alpha, nu, artificial, laminar, sps, repulsive, kgc, kc) &
    !$omp private(si, sj, i, j, jz, jxx, jx, c, xi, zi, ui, wi, rhoi, pri, ci, ri, voli, sxxi, sxzi, szzi) &
    !$omp private(ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz) &
    !$omp private(drx, drz, rr2, wab, frx, frz, f1, f2, dux, duz, dot, vgrad, mj, rhoj, inv_r2e) &
    !$omp private(pterm, pvisc, mu, lam, ften, fx, fz, bi, bj) &
    !$omp reduction(max:vmax)
    do si = 1, cl%n
       i = cl%order(si)
       xi = cl%xs(si); zi = cl%zs(si)
       ui = wk%us(si); wi = wk%ws(si)
       rhoi = wk%rhos(si); ci = wk%css(si); ri = wk%rs(si); pri = wk%prs(si); voli = wk%vols(si)
       sxxi = wk%sxx(si); sxzi = wk%sxz(si); szzi = wk%szz(si)
       bi = wk%bnd(si)
       if (bi .and. repulsive) cycle                   ! repulsive boundaries have no rates
       ax = 0.0_wp; az = 0.0_wp; ar = 0.0_wp; ate = 0.0_wp; uxs = 0.0_wp; wxs = 0.0_wp; wsum = 0.0_wp
       gxx = 0.0_wp; gxz = 0.0_wp; gzx = 0.0_wp; gzz = 0.0_wp
       do jz = max(cl%pcz(si) - 1, 1), min(cl%pcz(si) + 1, cl%ncz)
          do jxx = cl%pcx(si) - 1, cl%pcx(si) + 1
             jx = cell_column(cl, jxx)
             if (jx < 1) cycle
             c = jx + (jz - 1) * cl%ncx
             do sj = cl%cell_start(c), cl%cell_start(c + 1) - 1
                if (sj == si) cycle
                bj = wk%bnd(sj)
                if (bi .and. bj) cycle                   ! no boundary-boundary pairs
                drx = neighbour_dx(cl, xi - cl%xs(sj))
                drz = zi - cl%zs(sj)
                rr2 = drx * drx + drz * drz
                if (rr2 >= four_h2 .or. rr2 < 1.0e-18_wp) cycle
                call kernel_eval(kp, drx, drz, rr2, wab, frx, frz)
                dux = ui - wk%us(sj)
                duz = wi - wk%ws(sj)
                inv_r2e = 1.0_wp / (rr2 + eta2)
                if (repulsive .and. bj) then
                   ! Fluid i near boundary particle j: repulsive force and wall viscosity only.
                   j = cl%order(sj)
                   call repulsive_force(cfg, st%cs0, h, drx, drz, dux, duz, ci, zi, st%bnx(j), st%bnz(j), &
                        st%bdb_minus(j), st%bdb_plus(j), cl%zs(sj), wk%us(sj), wk%ws(sj), fx, fz)
                   lam = voli * cfg%visc_wall * (drx * frx + drz * frz) * inv_r2e
                   ax = ax + fx + lam * dux
                   az = az + fz + lam * duz
                   cycle
                end if
                if (kgc .and. .not. bi) then
                   ! Kernel gradient correction: grad W -> L_i grad W (sphysics_reference.md §2.5)
                   f1 = wk%l11(si) * frx + wk%l12(si) * frz
                   f2 = wk%l21(si) * frx + wk%l22(si) * frz
                   frx = f1; frz = f2
                end if
                mj = wk%ms(sj)
                rhoj = wk%rhos(sj)
                dot = drx * dux + drz * duz
                vgrad = dux * frx + duz * frz
                ! Continuity, seed Eq. 4: drho_i/dt = sum_j m_j (u_i - u_j).grad_i W_ij
                ar = ar + mj * vgrad
                vmax = max(vmax, dot * inv_r2e)
                if (bi) cycle                            ! dynamic boundary particles: density only
                ! Momentum, seed Eq. 5: pressure and artificial viscosity (Eq. 6)
                pterm = pri + wk%prs(sj)
                pvisc = 0.0_wp
                if (artificial .and. dot < 0.0_wp) then
                   mu = h * dot * inv_r2e
                   pvisc = -alpha * (ci + wk%css(sj)) * mu / (rhoi + rhoj)
                end if
                ften = 0.0_wp
                if (kp%tensile) ften = (ri + wk%rs(sj)) * (wab * kp%inv_wdp)**4
                ax = ax - mj * (pterm + pvisc + ften) * frx
                az = az - mj * (pterm + pvisc + ften) * frz
                ! Thermal energy: de_i/dt = 1/2 sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2 + Pi_ij) v_ij.grad W
                ate = ate + 0.5_wp * mj * (pterm + pvisc) * vgrad
                if (laminar) then
                   ! Laminar viscosity (Lo & Shao 2002), seed Eq. 5 last term
                   lam = mj * 4.0_wp * nu / (rhoi + rhoj) * (drx * frx + drz * frz) * inv_r2e
                   ax = ax + lam * dux
                   az = az + lam * duz
                end if
                if (sps) then
                   ! SPS stress divergence: sum_j m_j (tau_i/rho_i^2 + tau_j/rho_j^2) . grad W (Eq. 10)
                   ax = ax + mj * ((sxxi + wk%sxx(sj)) * frx + (sxzi + wk%sxz(sj)) * frz)
                   az = az + mj * ((sxzi + wk%sxz(sj)) * frx + (szzi + wk%szz(sj)) * frz)
                end if
                ! XSPH, seed Eq. 7 (rho_bar = (rho_i + rho_j)/2)
                uxs = uxs - 2.0_wp * mj * dux * wab / (rhoi + rhoj)
                wxs = wxs - 2.0_wp * mj * duz * wab / (rhoi + rhoj)
                if (kc) wsum = wsum + wk%vols(sj) * wab
                ! Velocity gradient d u_a / d x_b = sum_j V_j (u_j - u_i)_a dW/dx_b
                gxx = gxx - wk%vols(sj) * dux * frx
                gxz = gxz - wk%vols(sj) * dux * frz
                gzx = gzx - wk%vols(sj) * duz * frx
                gzz = gzz - wk%vols(sj) * duz * frz
             end do
          end do
       end do
       if (kc) then
          ! Kernel (Shepard) correction of XSPH (sphysics_reference.md §2.5)
          wsum = wsum + kp%adh * voli
          if (wsum >= 0.1_wp) then
             uxs = uxs / wsum
             wxs = wxs / wsum
          end if
       end if
       st%dudt(i) = ax
       st%dwdt(i) = az
       st%drhodt(i) = ar
       st%dtedt(i) = ate
       st%xcor(i) = cfg%eps * uxs
       st%zcor(i) = cfg%eps * wxs
       st%dudx(i) = gxx; st%dudz(i) = gxz; st%dwdx(i) = gzx; st%dwdz(i) = gzz
    end do
    !$omp end parallel do
    st%visc_dt = vmax
  end subroutine ac_rates
end module sph_ac

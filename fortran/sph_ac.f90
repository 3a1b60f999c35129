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
  use sph_divide, only: cell_list
  implicit none
  private

  integer, parameter, public :: visc_artificial = 1
  integer, parameter, public :: visc_laminar = 2

  !> Field copies in cell-sorted order (cache locality in the pair loop).
  type, public :: ac_work
     real(wp), allocatable :: us(:), ws(:), rhos(:), ps(:), ms(:), css(:), rs(:)
     logical, allocatable :: bnd(:)
  end type ac_work

  public :: ac_rates, gather_sorted

contains

  !> Copy the fields of the particles in `cl` into sorted order.
  subroutine gather_sorted(st, cl, wk)
    type(sph_state), intent(in) :: st
    type(cell_list), intent(in) :: cl
    type(ac_work), intent(inout) :: wk
    integer :: s, i
    real(wp) :: pr, r2

    if (.not. allocated(wk%us)) then
       allocate (wk%us(0), wk%ws(0), wk%rhos(0), wk%ps(0), wk%ms(0), wk%css(0), wk%rs(0), wk%bnd(0))
    end if
    if (size(wk%us) < cl%n) then
       deallocate (wk%us, wk%ws, wk%rhos, wk%ps, wk%ms, wk%css, wk%rs, wk%bnd)
       allocate (wk%us(cl%n), wk%ws(cl%n), wk%rhos(cl%n), wk%ps(cl%n), wk%ms(cl%n), &
            wk%css(cl%n), wk%rs(cl%n), wk%bnd(cl%n))
    end if
    !$omp parallel do schedule(static) private(i, pr, r2)
    do s = 1, cl%n
       i = cl%order(s)
       wk%us(s) = st%u(i)
       wk%ws(s) = st%w(i)
       wk%rhos(s) = st%rho(i)
       wk%ps(s) = st%p(i)
       wk%ms(s) = st%mass(i)
       wk%css(s) = st%cs(i)
       wk%bnd(s) = (i <= st%nb)
       ! Tensile-correction coefficient R (Monaghan 2000; sphysics_reference.md §2.2)
       pr = st%p(i)
       r2 = st%rho(i) * st%rho(i)
       if (pr > 0.0_wp) then
          wk%rs(s) = 0.01_wp * pr / r2
       else
          wk%rs(s) = 0.2_wp * abs(pr) / r2
       end if
    end do
    !$omp end parallel do
  end subroutine gather_sorted

  !> Pair-loop rates for every particle in the cell list: continuity (seed
  !> Eq. 4), momentum (Eq. 5) with artificial (Eq. 6) or laminar (Lo & Shao
  !> 2002) viscosity and the tensile correction, XSPH (Eq. 7) and thermal
  !> energy. Gravity is not included here. Also returns the viscous
  !> time-step metric max r.v/(r^2 + eta^2) in st%visc_dt.
  subroutine ac_rates(cfg, st, kp, cl, wk)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(kernel_params), intent(in) :: kp
    type(cell_list), intent(in) :: cl
    type(ac_work), intent(in) :: wk
    integer :: si, sj, i, kx, kz, jx, jz, c
    real(wp) :: four_h2, eta2, alpha, nu, h
    real(wp) :: xi, zi, ui, wi, rhoi, pi_r2, ci, ri
    real(wp) :: ax, az, ar, ate, uxs, wxs, vmax
    real(wp) :: drx, drz, rr2, wab, frx, frz, dux, duz, dot, vgrad, mj, rhoj
    real(wp) :: pterm, pvisc, mu, lam, ften, rhobar
    logical :: bi, artificial, laminar

    four_h2 = 4.0_wp * kp%h * kp%h
    h = kp%h
    eta2 = 0.01_wp * h * h              ! eta^2 = 0.01 h^2 (seed Eq. 6)
    artificial = (cfg%i_viscos == visc_artificial)
    laminar = (cfg%i_viscos == visc_laminar)
    alpha = 0.0_wp; nu = 0.0_wp
    if (artificial) alpha = cfg%viscos_val
    if (laminar) nu = cfg%viscos_val
    vmax = 0.0_wp

    !$omp parallel do schedule(dynamic, 256) default(none) &
    !$omp shared(cfg, st, kp, cl, wk, four_h2, h, eta2, alpha, nu, artificial, laminar) &
    !$omp private(si, sj, i, kx, kz, jx, jz, c, xi, zi, ui, wi, rhoi, pi_r2, ci, ri) &
    !$omp private(ax, az, ar, ate, uxs, wxs, drx, drz, rr2, wab, frx, frz, dux, duz, dot, vgrad) &
    !$omp private(mj, rhoj, pterm, pvisc, mu, lam, ften, rhobar, bi) &
    !$omp reduction(max:vmax)
    do si = 1, cl%n
       i = cl%order(si)
       xi = cl%xs(si); zi = cl%zs(si)
       ui = wk%us(si); wi = wk%ws(si)
       rhoi = wk%rhos(si); ci = wk%css(si); ri = wk%rs(si)
       pi_r2 = wk%ps(si) / (rhoi * rhoi)
       bi = wk%bnd(si)
       ax = 0.0_wp; az = 0.0_wp; ar = 0.0_wp; ate = 0.0_wp; uxs = 0.0_wp; wxs = 0.0_wp
       do jz = max(cl%pcz(si) - 1, 1), min(cl%pcz(si) + 1, cl%ncz)
          do jx = max(cl%pcx(si) - 1, 1), min(cl%pcx(si) + 1, cl%ncx)
             c = jx + (jz - 1) * cl%ncx
             do sj = cl%cell_start(c), cl%cell_start(c + 1) - 1
                if (sj == si) cycle
                if (bi .and. wk%bnd(sj)) cycle          ! no boundary-boundary pairs
                drx = xi - cl%xs(sj)
                drz = zi - cl%zs(sj)
                rr2 = drx * drx + drz * drz
                if (rr2 >= four_h2 .or. rr2 < 1.0e-18_wp) cycle
                call kernel_eval(kp, drx, drz, rr2, wab, frx, frz)
                mj = wk%ms(sj)
                rhoj = wk%rhos(sj)
                dux = ui - wk%us(sj)
                duz = wi - wk%ws(sj)
                dot = drx * dux + drz * duz
                vgrad = dux * frx + duz * frz
                ! Continuity, seed Eq. 4: drho_i/dt = sum_j m_j (u_i - u_j).grad_i W_ij
                ar = ar + mj * vgrad
                vmax = max(vmax, dot / (rr2 + eta2))
                if (bi) cycle                            ! boundary particles: density only
                ! Momentum, seed Eq. 5 (pressure part)
                pterm = pi_r2 + wk%ps(sj) / (rhoj * rhoj)
                ! Artificial viscosity, seed Eq. 6: Pi_ij = -alpha mu c_bar / rho_bar
                pvisc = 0.0_wp
                if (artificial .and. dot < 0.0_wp) then
                   mu = h * dot / (rr2 + eta2)
                   pvisc = -alpha * 0.5_wp * (ci + wk%css(sj)) * mu / (0.5_wp * (rhoi + rhoj))
                end if
                ften = 0.0_wp
                if (kp%tensile) ften = (ri + wk%rs(sj)) * (wab * kp%inv_wdp)**4
                ax = ax - mj * (pterm + pvisc + ften) * frx
                az = az - mj * (pterm + pvisc + ften) * frz
                ! Thermal energy: de_i/dt = 1/2 sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2 + Pi_ij) v_ij.grad W
                ate = ate + 0.5_wp * mj * (pterm + pvisc) * vgrad
                if (laminar) then
                   ! Laminar viscosity (Lo & Shao 2002), seed Eq. 5 last term
                   lam = mj * 4.0_wp * nu / (rhoi + rhoj) * (drx * frx + drz * frz) / (rr2 + eta2)
                   ax = ax + lam * dux
                   az = az + lam * duz
                end if
                ! XSPH, seed Eq. 7 (rho_bar = (rho_i + rho_j)/2)
                rhobar = 0.5_wp * (rhoi + rhoj)
                uxs = uxs - mj * dux * wab / rhobar
                wxs = wxs - mj * duz * wab / rhobar
             end do
          end do
       end do
       st%dudt(i) = ax
       st%dwdt(i) = az
       st%drhodt(i) = ar
       st%dtedt(i) = ate
       st%xcor(i) = cfg%eps * uxs
       st%zcor(i) = cfg%eps * wxs
    end do
    !$omp end parallel do
    st%visc_dt = vmax
  end subroutine ac_rates
end module sph_ac

!> Rates of change: the SPH pair loop (SPHysics ac / celij / self).
!>
!> Every pair of particles closer than 2h is evaluated once, from the cell
!> list (see ac_rates), and both particles' rates are updated.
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
     ! Rate accumulators in sorted order (written for both particles of a pair).
     real(wp), allocatable :: ax(:), az(:), ar(:), ate(:), uxs(:), wxs(:), wsum(:)
     real(wp), allocatable :: gxx(:), gxz(:), gzx(:), gzz(:)
  end type ac_work

  !> Loop-invariant switches and constants of the pair loop.
  type :: pair_options
     real(wp) :: four_h2 = 0.0_wp, h = 0.0_wp, eta2 = 0.0_wp
     real(wp) :: alpha = 0.0_wp, nu = 0.0_wp, visc_wall = 0.0_wp, cs0 = 0.0_wp
     logical :: artificial = .false., laminar = .false., sps = .false.
     logical :: repulsive = .false., kgc = .false., kc = .false.
  end type pair_options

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
  !>
  !> Each pair is evaluated once (a cell with itself and its E, N, NE and NW
  !> neighbours, as SPHysics' celij/self) and both particles are updated.
  !> Threads work on stripes of two cell columns: the stripes of one colour
  !> (even or odd) write to disjoint columns, so there are no data races and
  !> no atomics; in an X-periodic domain the last stripe runs on its own.
  subroutine ac_rates(cfg, st, kp, cl, wk)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(kernel_params), intent(in) :: kp
    type(cell_list), intent(in) :: cl
    type(ac_work), intent(inout) :: wk
    type(pair_options) :: op
    integer :: nstripe, colour, sp, s, i, last, first_sp
    real(wp) :: vmax

    op%four_h2 = 4.0_wp * kp%h * kp%h
    op%h = kp%h
    op%eta2 = 0.01_wp * kp%h * kp%h              ! eta^2 = 0.01 h^2 (seed Eq. 6)
    op%artificial = (cfg%i_viscos == visc_artificial)
    op%laminar = (cfg%i_viscos == visc_laminar .or. cfg%i_viscos == visc_laminar_sps)
    op%sps = (cfg%i_viscos == visc_laminar_sps)
    op%repulsive = (cfg%ibc == bc_repulsive)
    op%kgc = (cfg%i_kernel_correction == kc_gradient)
    op%kc = (cfg%i_kernel_correction == kc_shepard)
    op%alpha = 0.0_wp; op%nu = 0.0_wp
    if (op%artificial) op%alpha = cfg%viscos_val
    if (op%laminar) op%nu = cfg%viscos_val
    op%visc_wall = cfg%visc_wall
    op%cs0 = st%cs0

    call ensure_accumulators(wk, cl%n)
    !$omp parallel do schedule(static)
    do s = 1, cl%n
       wk%ax(s) = 0.0_wp; wk%az(s) = 0.0_wp; wk%ar(s) = 0.0_wp; wk%ate(s) = 0.0_wp
       wk%uxs(s) = 0.0_wp; wk%wxs(s) = 0.0_wp; wk%wsum(s) = 0.0_wp
       wk%gxx(s) = 0.0_wp; wk%gxz(s) = 0.0_wp; wk%gzx(s) = 0.0_wp; wk%gzz(s) = 0.0_wp
    end do
    !$omp end parallel do

    vmax = 0.0_wp
    nstripe = (cl%ncx + 1) / 2
    last = nstripe
    if (.not. cl%periodic) last = nstripe + 1     ! no lone last stripe
    do colour = 0, 1
       first_sp = 1 + colour
       !$omp parallel do schedule(dynamic, 1) reduction(max:vmax)
       do sp = first_sp, nstripe, 2
          if (sp == last) cycle
          call stripe_pairs(cfg, st, kp, cl, wk, op, sp, vmax)
       end do
       !$omp end parallel do
    end do
    if (cl%periodic) call stripe_pairs(cfg, st, kp, cl, wk, op, nstripe, vmax)
    st%visc_dt = vmax

    !$omp parallel do schedule(static) private(i)
    do s = 1, cl%n
       i = cl%order(s)
       if (op%kc .and. .not. wk%bnd(s)) then
          ! Kernel (Shepard) correction of XSPH (sphysics_reference.md §2.5)
          wk%wsum(s) = wk%wsum(s) + kp%adh * wk%vols(s)
          if (wk%wsum(s) >= 0.1_wp) then
             wk%uxs(s) = wk%uxs(s) / wk%wsum(s)
             wk%wxs(s) = wk%wxs(s) / wk%wsum(s)
          end if
       end if
       st%dudt(i) = wk%ax(s)
       st%dwdt(i) = wk%az(s)
       st%drhodt(i) = wk%ar(s)
       st%dtedt(i) = wk%ate(s)
       st%xcor(i) = cfg%eps * wk%uxs(s)
       st%zcor(i) = cfg%eps * wk%wxs(s)
       st%dudx(i) = wk%gxx(s); st%dudz(i) = wk%gxz(s); st%dwdx(i) = wk%gzx(s); st%dwdz(i) = wk%gzz(s)
    end do
    !$omp end parallel do
  end subroutine ac_rates

  !> All pairs of the cells in stripe `sp` (columns 2sp-1 and 2sp) with
  !> themselves and their E, N, NE and NW neighbours.
  subroutine stripe_pairs(cfg, st, kp, cl, wk, op, sp, vmax)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(in) :: st
    type(kernel_params), intent(in) :: kp
    type(cell_list), intent(in) :: cl
    type(ac_work), intent(inout) :: wk
    type(pair_options), intent(in) :: op
    integer, intent(in) :: sp
    real(wp), intent(inout) :: vmax
    integer :: kx, kz, c, c2, si, sj, k, jx, jz
    integer, parameter :: ox(4) = [1, -1, 0, 1], oz(4) = [0, 1, 1, 1]   ! E, NW, N, NE

    do kx = 2 * sp - 1, min(2 * sp, cl%ncx)
       do kz = 1, cl%ncz
          c = kx + (kz - 1) * cl%ncx
          do si = cl%cell_start(c), cl%cell_start(c + 1) - 1
             do sj = si + 1, cl%cell_start(c + 1) - 1
                call pair(cfg, st, kp, cl, wk, op, si, sj, vmax)
             end do
          end do
          do k = 1, 4
             jz = kz + oz(k)
             if (jz > cl%ncz) cycle
             jx = cell_column(cl, kx + ox(k))
             if (jx < 1) cycle
             c2 = jx + (jz - 1) * cl%ncx
             do si = cl%cell_start(c), cl%cell_start(c + 1) - 1
                do sj = cl%cell_start(c2), cl%cell_start(c2 + 1) - 1
                   call pair(cfg, st, kp, cl, wk, op, si, sj, vmax)
                end do
             end do
          end do
       end do
    end do
  end subroutine stripe_pairs

  !> One pair (sorted slots si, sj): both particles' contributions.
  !> r = r_i - r_j, v = v_i - v_j, grad_j W = -grad_i W (before KGC).
  subroutine pair(cfg, st, kp, cl, wk, op, si, sj, vmax)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(in) :: st
    type(kernel_params), intent(in) :: kp
    type(cell_list), intent(in) :: cl
    type(ac_work), intent(inout) :: wk
    type(pair_options), intent(in) :: op
    integer, intent(in) :: si, sj
    real(wp), intent(inout) :: vmax
    real(wp) :: drx, drz, rr2, wab, frx, frz, fix, fiz, fjx, fjz, dux, duz, dot, inv_r2e
    real(wp) :: mi, mj, rhoi, rhoj, pterm, pvisc, ften, mu, lam, rsum, xsph, sx, sz
    real(wp) :: fx, fz, cf
    integer :: jb
    logical :: bi, bj

    bi = wk%bnd(si); bj = wk%bnd(sj)
    if (bi .and. bj) return                       ! no boundary-boundary pairs
    drx = neighbour_dx(cl, cl%xs(si) - cl%xs(sj))
    drz = cl%zs(si) - cl%zs(sj)
    rr2 = drx * drx + drz * drz
    if (rr2 >= op%four_h2 .or. rr2 < 1.0e-18_wp) return
    call kernel_eval(kp, drx, drz, rr2, wab, frx, frz)
    dux = wk%us(si) - wk%us(sj)
    duz = wk%ws(si) - wk%ws(sj)
    inv_r2e = 1.0_wp / (rr2 + op%eta2)

    if (op%repulsive .and. (bi .or. bj)) then
       ! Fluid particle next to a repulsive boundary particle: wall force and wall
       ! viscosity on the fluid particle only (sphysics_reference.md §2.10).
       if (bj) then
          jb = cl%order(sj)
          call repulsive_force(cfg, op%cs0, op%h, drx, drz, dux, duz, wk%css(si), cl%zs(si), st%bnx(jb), &
               st%bnz(jb), st%bdb_minus(jb), st%bdb_plus(jb), cl%zs(sj), wk%us(sj), wk%ws(sj), fx, fz)
          lam = wk%vols(si) * op%visc_wall * (drx * frx + drz * frz) * inv_r2e
          wk%ax(si) = wk%ax(si) + fx + lam * dux
          wk%az(si) = wk%az(si) + fz + lam * duz
       else
          jb = cl%order(si)
          call repulsive_force(cfg, op%cs0, op%h, -drx, -drz, -dux, -duz, wk%css(sj), cl%zs(sj), st%bnx(jb), &
               st%bnz(jb), st%bdb_minus(jb), st%bdb_plus(jb), cl%zs(si), wk%us(si), wk%ws(si), fx, fz)
          lam = wk%vols(sj) * op%visc_wall * (drx * frx + drz * frz) * inv_r2e
          wk%ax(sj) = wk%ax(sj) + fx - lam * dux
          wk%az(sj) = wk%az(sj) + fz - lam * duz
       end if
       return
    end if

    ! Kernel gradients seen by i and by j (KGC: L grad W, sphysics_reference.md §2.5)
    fix = frx; fiz = frz; fjx = -frx; fjz = -frz
    if (op%kgc) then
       if (.not. bi) then
          fix = wk%l11(si) * frx + wk%l12(si) * frz
          fiz = wk%l21(si) * frx + wk%l22(si) * frz
       end if
       if (.not. bj) then
          fjx = -(wk%l11(sj) * frx + wk%l12(sj) * frz)
          fjz = -(wk%l21(sj) * frx + wk%l22(sj) * frz)
       end if
    end if
    mi = wk%ms(si); mj = wk%ms(sj)
    rhoi = wk%rhos(si); rhoj = wk%rhos(sj)
    dot = drx * dux + drz * duz
    vmax = max(vmax, dot * inv_r2e)
    ! Continuity, seed Eq. 4: drho_i/dt = sum_j m_j (v_i - v_j).grad_i W_ij
    wk%ar(si) = wk%ar(si) + mj * (dux * fix + duz * fiz)
    wk%ar(sj) = wk%ar(sj) - mi * (dux * fjx + duz * fjz)

    ! Momentum, seed Eq. 5: pressure, artificial viscosity (Eq. 6), tensile term
    pterm = wk%prs(si) + wk%prs(sj)
    pvisc = 0.0_wp
    if (op%artificial .and. dot < 0.0_wp) then
       mu = op%h * dot * inv_r2e
       pvisc = -op%alpha * (wk%css(si) + wk%css(sj)) * mu / (rhoi + rhoj)
    end if
    ften = 0.0_wp
    if (kp%tensile) ften = (wk%rs(si) + wk%rs(sj)) * (wab * kp%inv_wdp)**4
    rsum = 1.0_wp / (rhoi + rhoj)
    xsph = 2.0_wp * wab * rsum
    if (.not. bi) then
       cf = mj * (pterm + pvisc + ften)
       wk%ax(si) = wk%ax(si) - cf * fix
       wk%az(si) = wk%az(si) - cf * fiz
       ! Thermal energy: de_i/dt = 1/2 sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2 + Pi_ij) v_ij.grad W
       wk%ate(si) = wk%ate(si) + 0.5_wp * mj * (pterm + pvisc) * (dux * fix + duz * fiz)
       if (op%laminar) then
          ! Laminar viscosity (Lo & Shao 2002), seed Eq. 5 last term
          lam = mj * 4.0_wp * op%nu * rsum * (drx * fix + drz * fiz) * inv_r2e
          wk%ax(si) = wk%ax(si) + lam * dux
          wk%az(si) = wk%az(si) + lam * duz
       end if
       if (op%sps) then
          ! SPS stress divergence: sum_j m_j (tau_i/rho_i^2 + tau_j/rho_j^2) . grad W (Eq. 10)
          sx = (wk%sxx(si) + wk%sxx(sj)) * fix + (wk%sxz(si) + wk%sxz(sj)) * fiz
          sz = (wk%sxz(si) + wk%sxz(sj)) * fix + (wk%szz(si) + wk%szz(sj)) * fiz
          wk%ax(si) = wk%ax(si) + mj * sx
          wk%az(si) = wk%az(si) + mj * sz
       end if
       ! XSPH, seed Eq. 7 (rho_bar = (rho_i + rho_j)/2)
       wk%uxs(si) = wk%uxs(si) - mj * dux * xsph
       wk%wxs(si) = wk%wxs(si) - mj * duz * xsph
       if (op%kc) wk%wsum(si) = wk%wsum(si) + wk%vols(sj) * wab
       ! Velocity gradient d u_a / d x_b = sum_j V_j (u_j - u_i)_a dW/dx_b
       wk%gxx(si) = wk%gxx(si) - wk%vols(sj) * dux * fix
       wk%gxz(si) = wk%gxz(si) - wk%vols(sj) * dux * fiz
       wk%gzx(si) = wk%gzx(si) - wk%vols(sj) * duz * fix
       wk%gzz(si) = wk%gzz(si) - wk%vols(sj) * duz * fiz
    end if
    if (.not. bj) then
       cf = mi * (pterm + pvisc + ften)
       wk%ax(sj) = wk%ax(sj) - cf * fjx
       wk%az(sj) = wk%az(sj) - cf * fjz
       wk%ate(sj) = wk%ate(sj) - 0.5_wp * mi * (pterm + pvisc) * (dux * fjx + duz * fjz)
       if (op%laminar) then
          lam = mi * 4.0_wp * op%nu * rsum * (-drx * fjx - drz * fjz) * inv_r2e
          wk%ax(sj) = wk%ax(sj) - lam * dux
          wk%az(sj) = wk%az(sj) - lam * duz
       end if
       if (op%sps) then
          sx = (wk%sxx(si) + wk%sxx(sj)) * fjx + (wk%sxz(si) + wk%sxz(sj)) * fjz
          sz = (wk%sxz(si) + wk%sxz(sj)) * fjx + (wk%szz(si) + wk%szz(sj)) * fjz
          wk%ax(sj) = wk%ax(sj) + mi * sx
          wk%az(sj) = wk%az(sj) + mi * sz
       end if
       wk%uxs(sj) = wk%uxs(sj) + mi * dux * xsph
       wk%wxs(sj) = wk%wxs(sj) + mi * duz * xsph
       if (op%kc) wk%wsum(sj) = wk%wsum(sj) + wk%vols(si) * wab
       wk%gxx(sj) = wk%gxx(sj) + wk%vols(si) * dux * fjx
       wk%gxz(sj) = wk%gxz(sj) + wk%vols(si) * dux * fjz
       wk%gzx(sj) = wk%gzx(sj) + wk%vols(si) * duz * fjx
       wk%gzz(sj) = wk%gzz(sj) + wk%vols(si) * duz * fjz
    end if
  end subroutine pair

  subroutine ensure_accumulators(wk, n)
    type(ac_work), intent(inout) :: wk
    integer, intent(in) :: n
    if (allocated(wk%ax)) then
       if (size(wk%ax) >= n) return
       deallocate (wk%ax, wk%az, wk%ar, wk%ate, wk%uxs, wk%wxs, wk%wsum, wk%gxx, wk%gxz, wk%gzx, wk%gzz)
    end if
    allocate (wk%ax(n), wk%az(n), wk%ar(n), wk%ate(n), wk%uxs(n), wk%wxs(n), wk%wsum(n), &
         wk%gxx(n), wk%gxz(n), wk%gzx(n), wk%gzz(n))
  end subroutine ensure_accumulators
end module sph_ac

!> Rates of change: the SPH pair sums (SPHysics ac / celij / self).
!>
!> Every particle gathers over its own neighbour list (sph_neighbours): its
!> sums are kept in registers and only its own rates are written, so the
!> loop over particles is trivially parallel and deterministic. The options
!> are dispatched per particle, outside the pair loops: one pair loop per
!> viscosity model (artificial, laminar/SPS), KGC applied to the chunk of
!> kernel gradients before the loop, a separate loop for the repulsive wall
!> force. Every pair term is the arithmetic of SPHysics' pair (seed Eq. 4-7,
!> 10), evaluated from particle i's side; for j's side the operands swap
!> (r_ji = -r_ij exactly), so the pair terms are exactly antisymmetric.
module sph_ac
  use sph_kinds, only: wp
  use sph_types, only: sph_config, sph_state, kind_fluid
  use sph_kernel, only: kernel_params
  use sph_neighbours, only: neighbour_list, pair_chunk, chunk, load_chunk
  use sph_boundary, only: bc_repulsive, repulsive_force
  implicit none
  private

  integer, parameter, public :: visc_artificial = 1
  integer, parameter, public :: visc_laminar = 2
  integer, parameter, public :: visc_laminar_sps = 3
  integer, parameter, public :: kc_none = 0
  integer, parameter, public :: kc_shepard = 1
  integer, parameter, public :: kc_gradient = 2

  !> Per-particle quantities derived once per evaluation (slot order).
  type, public :: ac_work
     real(wp), allocatable :: prs(:)   !< P/rho^2
     real(wp), allocatable :: vol(:)   !< m/rho
     real(wp), allocatable :: rs(:)    !< tensile-correction coefficient R
  end type ac_work

  !> Loop-invariant constants of the pair sums.
  type :: pair_options
     real(wp) :: h = 0.0_wp, eta2 = 0.0_wp, alpha = 0.0_wp, nu = 0.0_wp
     real(wp) :: visc_wall = 0.0_wp, cs0 = 0.0_wp, eps = 0.0_wp
     logical :: laminar = .false., repulsive = .false., kgc = .false., kc = .false., tensile = .false.
  end type pair_options

  !> The sums of one particle.
  type :: sums
     real(wp) :: ax = 0.0_wp, az = 0.0_wp, ar = 0.0_wp, ate = 0.0_wp
     real(wp) :: uxs = 0.0_wp, wxs = 0.0_wp, wsum = 0.0_wp
     real(wp) :: gxx = 0.0_wp, gxz = 0.0_wp, gzx = 0.0_wp, gzz = 0.0_wp
     real(wp) :: vmax = -huge(1.0_wp)
  end type sums

  public :: ac_rates, derived_fields

contains

  !> P/rho^2, m/rho and the tensile coefficient R (Monaghan 2000;
  !> sphysics_reference.md §2.2) of every particle.
  subroutine derived_fields(st, wk)
    type(sph_state), intent(in) :: st
    type(ac_work), intent(inout) :: wk
    integer :: s
    real(wp) :: pr, r2
    if (allocated(wk%prs)) then
       if (size(wk%prs) /= st%np) deallocate (wk%prs, wk%vol, wk%rs)
    end if
    if (.not. allocated(wk%prs)) allocate (wk%prs(st%np), wk%vol(st%np), wk%rs(st%np))
    !$omp parallel do schedule(static) private(pr, r2)
    do s = 1, st%np
       pr = st%p(s)
       r2 = st%rho(s) * st%rho(s)
       wk%prs(s) = pr / r2
       wk%vol(s) = st%mass(s) / st%rho(s)
       if (pr > 0.0_wp) then
          wk%rs(s) = 0.01_wp * pr / r2
       else
          wk%rs(s) = 0.2_wp * abs(pr) / r2
       end if
    end do
    !$omp end parallel do
  end subroutine derived_fields

  !> Pair-sum rates of every active particle (gravity excluded): continuity
  !> (seed Eq. 4); momentum (Eq. 5) with artificial viscosity (Eq. 6), laminar
  !> viscosity (Lo & Shao 2002) and the SPS stress (Eq. 10-12, lagged by one
  !> evaluation), the tensile correction (Monaghan 2000) for the kernels that
  !> need it; XSPH (Eq. 7), with the Shepard normalisation for KC; thermal
  !> energy; the repulsive wall force for iBC = 1; and the velocity gradient
  !> (with KGC if selected). Needs `derived_fields` and, for KGC, the L
  !> matrices of this state. Returns vmax = max r.v/(r^2 + eta^2) over the
  !> SPH pairs and csmax = max cs over the active fluid.
  subroutine ac_rates(cfg, st, kp, nl, wk, vmax, csmax)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(kernel_params), intent(in) :: kp
    type(neighbour_list), intent(in) :: nl
    type(ac_work), intent(in) :: wk
    real(wp), intent(out) :: vmax, csmax
    type(pair_options) :: op
    type(pair_chunk) :: pc
    type(sums) :: sm
    integer :: i
    logical :: fluid

    op%h = kp%h
    op%eta2 = 0.01_wp * kp%h * kp%h              ! eta^2 = 0.01 h^2 (seed Eq. 6)
    op%laminar = (cfg%i_viscos == visc_laminar .or. cfg%i_viscos == visc_laminar_sps)
    op%repulsive = (cfg%ibc == bc_repulsive)
    op%kgc = (cfg%i_kernel_correction == kc_gradient)
    op%kc = (cfg%i_kernel_correction == kc_shepard)
    op%tensile = kp%tensile
    if (cfg%i_viscos == visc_artificial) op%alpha = cfg%viscos_val
    if (op%laminar) op%nu = cfg%viscos_val
    op%visc_wall = cfg%visc_wall
    op%cs0 = st%cs0
    op%eps = cfg%eps

    vmax = 0.0_wp
    csmax = 0.0_wp
    !$omp parallel do schedule(dynamic, 64) private(pc, sm, fluid) reduction(max:vmax, csmax)
    do i = 1, st%np
       sm = sums()
       fluid = (st%kind(i) == kind_fluid)
       if (st%iflag(i) /= 0) then
          if (fluid) then
             call fluid_sums(cfg, st, kp, nl, wk, op, i, pc, sm)
          else
             call boundary_sums(st, kp, nl, op%eta2, i, pc, sm)
          end if
       end if
       st%dudt(i) = sm%ax
       st%dwdt(i) = sm%az
       st%drhodt(i) = sm%ar
       st%dtedt(i) = sm%ate
       st%xcor(i) = op%eps * sm%uxs
       st%zcor(i) = op%eps * sm%wxs
       st%dudx(i) = sm%gxx; st%dudz(i) = sm%gxz; st%dwdx(i) = sm%gzx; st%dwdz(i) = sm%gzz
       vmax = max(vmax, sm%vmax)
       if (fluid .and. st%iflag(i) /= 0) csmax = max(csmax, st%cs(i))
    end do
    !$omp end parallel do
  end subroutine ac_rates

  !> The sums of fluid particle i over its SPH neighbours (fluid and, under
  !> DBC, boundary particles) and, under iBC = 1, its wall neighbours.
  subroutine fluid_sums(cfg, st, kp, nl, wk, op, i, pc, sm)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(in) :: st
    type(kernel_params), intent(in) :: kp
    type(neighbour_list), intent(in) :: nl
    type(ac_work), intent(in) :: wk
    type(pair_options), intent(in) :: op
    integer, intent(in) :: i
    type(pair_chunk), intent(inout) :: pc
    type(sums), intent(inout) :: sm
    integer :: k0, kend, m

    kend = nl%first(i + 1) - 1
    if (op%repulsive) kend = nl%first(i) + nl%nfl(i) - 1
    do k0 = nl%first(i), kend, chunk
       m = min(chunk, kend - k0 + 1)
       call load_chunk(nl, kp, st%x, st%z, i, k0, m, pc)
       if (op%kgc) call correct_gradients(st, i, pc)
       if (op%laminar) then
          call laminar_pairs(st, kp, wk, op, i, pc, sm)
       else
          call artificial_pairs(st, kp, wk, op, i, pc, sm)
       end if
    end do
    if (op%kc) then
       ! Kernel (Shepard) correction of XSPH (sphysics_reference.md §2.5)
       sm%wsum = sm%wsum + kp%adh * wk%vol(i)
       if (sm%wsum >= 0.1_wp) then
          sm%uxs = sm%uxs / sm%wsum
          sm%wxs = sm%wxs / sm%wsum
       end if
    end if
    if (op%repulsive) then
       do k0 = nl%first(i) + nl%nfl(i), nl%first(i + 1) - 1, chunk
          m = min(chunk, nl%first(i + 1) - k0)
          call load_chunk(nl, kp, st%x, st%z, i, k0, m, pc)
          call wall_pairs(cfg, st, wk, op, i, pc, sm)
       end do
    end if
  end subroutine fluid_sums

  !> Boundary particle i (dynamic boundary): continuity over its fluid
  !> neighbours only (seed Eq. 4, no kernel correction for boundaries).
  subroutine boundary_sums(st, kp, nl, eta2, i, pc, sm)
    type(sph_state), intent(in) :: st
    type(kernel_params), intent(in) :: kp
    type(neighbour_list), intent(in) :: nl
    real(wp), intent(in) :: eta2
    integer, intent(in) :: i
    type(pair_chunk), intent(inout) :: pc
    type(sums), intent(inout) :: sm
    integer :: k0, kend, m, k, j
    real(wp) :: dux, duz, dot, ar, vm, ui, wi
    kend = nl%first(i) + nl%nfl(i) - 1
    ui = st%u(i); wi = st%w(i)
    do k0 = nl%first(i), kend, chunk
       m = min(chunk, kend - k0 + 1)
       call load_chunk(nl, kp, st%x, st%z, i, k0, m, pc)
       ar = 0.0_wp
       vm = -huge(1.0_wp)
       !$omp simd private(j, dux, duz, dot) reduction(+:ar) reduction(max:vm)
       do k = 1, m
          j = pc%j(k)
          dux = ui - st%u(j)
          duz = wi - st%w(j)
          dot = pc%drx(k) * dux + pc%drz(k) * duz
          vm = max(vm, merge(dot * (1.0_wp / (pc%rr2(k) + eta2)), -huge(1.0_wp), pc%inr(k) > 0.0_wp))
          ar = ar + st%mass(j) * (dux * pc%frx(k) + duz * pc%frz(k))
       end do
       sm%ar = sm%ar + ar
       sm%vmax = max(sm%vmax, vm)
    end do
  end subroutine boundary_sums

  !> KGC: grad W -> L_i grad W for the chunk (sphysics_reference.md §2.5).
  pure subroutine correct_gradients(st, i, pc)
    type(sph_state), intent(in) :: st
    integer, intent(in) :: i
    type(pair_chunk), intent(inout) :: pc
    integer :: k
    real(wp) :: l11, l12, l21, l22, fx, fz
    l11 = st%l11(i); l12 = st%l12(i); l21 = st%l21(i); l22 = st%l22(i)
    !$omp simd private(fx, fz)
    do k = 1, pc%m
       fx = pc%frx(k); fz = pc%frz(k)
       pc%frx(k) = l11 * fx + l12 * fz
       pc%frz(k) = l21 * fx + l22 * fz
    end do
  end subroutine correct_gradients

  !> Pair terms with artificial viscosity (seed Eq. 5-7): continuity, pressure,
  !> Pi_ij (approaching pairs), tensile term, thermal energy, XSPH, the Shepard
  !> sum of KC and the velocity gradient.
  subroutine artificial_pairs(st, kp, wk, op, i, pc, sm)
    type(sph_state), intent(in) :: st
    type(kernel_params), intent(in) :: kp
    type(ac_work), intent(in) :: wk
    type(pair_options), intent(in) :: op
    integer, intent(in) :: i
    type(pair_chunk), intent(in) :: pc
    type(sums), intent(inout) :: sm
    integer :: k, j
    real(wp) :: ui, wi, rhoi, csi, prsi, rsi, fix, fiz, dux, duz, dot, inv_r2e, mj, vj, rhoj
    real(wp) :: pterm, pvisc, ften, mu, cf, xsph, rsum, tw, tfac, vf
    real(wp) :: ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz, vm
    ui = st%u(i); wi = st%w(i); rhoi = st%rho(i); csi = st%cs(i); prsi = wk%prs(i); rsi = wk%rs(i)
    tfac = 0.0_wp
    if (op%tensile) tfac = 1.0_wp
    ax = 0; az = 0; ar = 0; ate = 0; uxs = 0; wxs = 0; wsum = 0; gxx = 0; gxz = 0; gzx = 0; gzz = 0
    vm = -huge(1.0_wp)
    !$omp simd private(j, fix, fiz, dux, duz, dot, inv_r2e, mj, vj, rhoj, pterm, pvisc, ften, mu, cf, &
    !$omp& xsph, rsum, tw, vf) reduction(+:ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz) reduction(max:vm)
    do k = 1, pc%m
       j = pc%j(k)
       fix = pc%frx(k); fiz = pc%frz(k)
       dux = ui - st%u(j)
       duz = wi - st%w(j)
       inv_r2e = 1.0_wp / (pc%rr2(k) + op%eta2)
       dot = pc%drx(k) * dux + pc%drz(k) * duz
       vm = max(vm, merge(dot * inv_r2e, -huge(1.0_wp), pc%inr(k) > 0.0_wp))
       mj = st%mass(j); vj = wk%vol(j); rhoj = st%rho(j)
       vf = dux * fix + duz * fiz
       ! Continuity, seed Eq. 4: drho_i/dt = sum_j m_j (v_i - v_j).grad_i W_ij
       ar = ar + mj * vf
       ! Momentum, seed Eq. 5: pressure, artificial viscosity (Eq. 6), tensile term
       pterm = prsi + wk%prs(j)
       mu = op%h * dot * inv_r2e
       pvisc = merge(-op%alpha * (csi + st%cs(j)) * mu / (rhoi + rhoj), 0.0_wp, dot < 0.0_wp)
       tw = pc%w(k) * kp%inv_wdp
       ften = tfac * ((rsi + wk%rs(j)) * tw**4)
       cf = mj * (pterm + pvisc + ften)
       ax = ax - cf * fix
       az = az - cf * fiz
       ! Thermal energy: de_i/dt = 1/2 sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2 + Pi_ij) v_ij.grad W
       ate = ate + 0.5_wp * mj * (pterm + pvisc) * vf
       ! XSPH, seed Eq. 7 (rho_bar = (rho_i + rho_j)/2)
       rsum = 1.0_wp / (rhoi + rhoj)
       xsph = 2.0_wp * pc%w(k) * rsum
       uxs = uxs - mj * dux * xsph
       wxs = wxs - mj * duz * xsph
       wsum = wsum + vj * pc%w(k)
       ! Velocity gradient d u_a / d x_b = sum_j V_j (u_j - u_i)_a dW/dx_b
       gxx = gxx - vj * dux * fix
       gxz = gxz - vj * dux * fiz
       gzx = gzx - vj * duz * fix
       gzz = gzz - vj * duz * fiz
    end do
    sm%ax = sm%ax + ax; sm%az = sm%az + az; sm%ar = sm%ar + ar; sm%ate = sm%ate + ate
    sm%uxs = sm%uxs + uxs; sm%wxs = sm%wxs + wxs; sm%wsum = sm%wsum + wsum
    sm%gxx = sm%gxx + gxx; sm%gxz = sm%gxz + gxz; sm%gzx = sm%gzx + gzx; sm%gzz = sm%gzz + gzz
    sm%vmax = max(sm%vmax, vm)
  end subroutine artificial_pairs

  !> Pair terms with laminar viscosity (Lo & Shao 2002, seed Eq. 5 last term)
  !> and the SPS stress divergence sum_j m_j (tau_i/rho_i^2 + tau_j/rho_j^2).grad W
  !> (Eq. 10; the stresses are zero without SPS), plus the terms of
  !> `artificial_pairs` other than Pi_ij.
  subroutine laminar_pairs(st, kp, wk, op, i, pc, sm)
    type(sph_state), intent(in) :: st
    type(kernel_params), intent(in) :: kp
    type(ac_work), intent(in) :: wk
    type(pair_options), intent(in) :: op
    integer, intent(in) :: i
    type(pair_chunk), intent(in) :: pc
    type(sums), intent(inout) :: sm
    integer :: k, j
    real(wp) :: ui, wi, rhoi, prsi, rsi, sxxi, sxzi, szzi, fix, fiz, dux, duz, dot, inv_r2e, mj, vj, rhoj
    real(wp) :: pterm, ften, cf, xsph, rsum, tw, tfac, vf, lam, sx, sz, four_nu
    real(wp) :: ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz, vm
    ui = st%u(i); wi = st%w(i); rhoi = st%rho(i); prsi = wk%prs(i); rsi = wk%rs(i)
    sxxi = st%sps_xx(i); sxzi = st%sps_xz(i); szzi = st%sps_zz(i)
    four_nu = 4.0_wp * op%nu
    tfac = 0.0_wp
    if (op%tensile) tfac = 1.0_wp
    ax = 0; az = 0; ar = 0; ate = 0; uxs = 0; wxs = 0; wsum = 0; gxx = 0; gxz = 0; gzx = 0; gzz = 0
    vm = -huge(1.0_wp)
    !$omp simd private(j, fix, fiz, dux, duz, dot, inv_r2e, mj, vj, rhoj, pterm, ften, cf, xsph, rsum, &
    !$omp& tw, vf, lam, sx, sz) reduction(+:ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz) &
    !$omp& reduction(max:vm)
    do k = 1, pc%m
       j = pc%j(k)
       fix = pc%frx(k); fiz = pc%frz(k)
       dux = ui - st%u(j)
       duz = wi - st%w(j)
       inv_r2e = 1.0_wp / (pc%rr2(k) + op%eta2)
       dot = pc%drx(k) * dux + pc%drz(k) * duz
       vm = max(vm, merge(dot * inv_r2e, -huge(1.0_wp), pc%inr(k) > 0.0_wp))
       mj = st%mass(j); vj = wk%vol(j); rhoj = st%rho(j)
       vf = dux * fix + duz * fiz
       ar = ar + mj * vf                                        ! seed Eq. 4
       pterm = prsi + wk%prs(j)
       tw = pc%w(k) * kp%inv_wdp
       ften = tfac * ((rsi + wk%rs(j)) * tw**4)
       cf = mj * (pterm + ften)
       ax = ax - cf * fix
       az = az - cf * fiz
       ate = ate + 0.5_wp * mj * pterm * vf
       rsum = 1.0_wp / (rhoi + rhoj)
       ! Laminar viscosity: m_j 4 nu r.grad W / ((rho_i + rho_j)(r^2 + eta^2)) v_ij
       lam = mj * four_nu * rsum * (pc%drx(k) * fix + pc%drz(k) * fiz) * inv_r2e
       ax = ax + lam * dux
       az = az + lam * duz
       ! SPS stress divergence (Eq. 10)
       sx = (sxxi + st%sps_xx(j)) * fix + (sxzi + st%sps_xz(j)) * fiz
       sz = (sxzi + st%sps_xz(j)) * fix + (szzi + st%sps_zz(j)) * fiz
       ax = ax + mj * sx
       az = az + mj * sz
       xsph = 2.0_wp * pc%w(k) * rsum                           ! seed Eq. 7
       uxs = uxs - mj * dux * xsph
       wxs = wxs - mj * duz * xsph
       wsum = wsum + vj * pc%w(k)
       gxx = gxx - vj * dux * fix
       gxz = gxz - vj * dux * fiz
       gzx = gzx - vj * duz * fix
       gzz = gzz - vj * duz * fiz
    end do
    sm%ax = sm%ax + ax; sm%az = sm%az + az; sm%ar = sm%ar + ar; sm%ate = sm%ate + ate
    sm%uxs = sm%uxs + uxs; sm%wxs = sm%wxs + wxs; sm%wsum = sm%wsum + wsum
    sm%gxx = sm%gxx + gxx; sm%gxz = sm%gxz + gxz; sm%gzx = sm%gzx + gzx; sm%gzz = sm%gzz + gzz
    sm%vmax = max(sm%vmax, vm)
  end subroutine laminar_pairs

  !> Fluid particle i next to repulsive boundary particles: the wall force and
  !> the wall viscosity on the fluid particle only (sphysics_reference.md §2.10).
  subroutine wall_pairs(cfg, st, wk, op, i, pc, sm)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(in) :: st
    type(ac_work), intent(in) :: wk
    type(pair_options), intent(in) :: op
    integer, intent(in) :: i
    type(pair_chunk), intent(in) :: pc
    type(sums), intent(inout) :: sm
    integer :: k, j, jb
    real(wp) :: dux, duz, fx, fz, lam, inv_r2e
    do k = 1, pc%m
       if (pc%inr(k) < 0.5_wp) cycle
       j = pc%j(k)
       jb = st%id(j)
       dux = st%u(i) - st%u(j)
       duz = st%w(i) - st%w(j)
       inv_r2e = 1.0_wp / (pc%rr2(k) + op%eta2)
       call repulsive_force(cfg, op%cs0, op%h, pc%drx(k), pc%drz(k), dux, duz, st%cs(i), st%z(i), st%bnx(jb), &
            st%bnz(jb), st%bdb_minus(jb), st%bdb_plus(jb), st%z(j), st%u(j), st%w(j), fx, fz)
       lam = wk%vol(i) * op%visc_wall * (pc%drx(k) * pc%frx(k) + pc%drz(k) * pc%frz(k)) * inv_r2e
       sm%ax = sm%ax + fx + lam * dux
       sm%az = sm%az + fz + lam * duz
    end do
  end subroutine wall_pairs
end module sph_ac

!> The low-dissipation ("modern") pair terms beside the SPHysics scheme (issue 16 item 2):
!>
!> * density diffusion in the continuity equation (delta-SPH, Molteni & Colagrossi 2009,
!>   J. Comput. Phys. 180, 861, Eq. 13, with the hydrostatic correction of Fourtakas,
!>   Dominguez, Vacondio & Rogers 2019, Comput. Fluids 190, 346, Eq. 22-23), fluid-fluid
!>   pairs only:
!>
!>       D_i = 2 delta h c0 sum_j (rho_j - rho_i - rho^H_ji) (x_j - x_i).grad_i W_ij / (r_ij^2 + eta^2) V_j,
!>       rho^H_ji = rho0 [(1 + rho0 g (z_i - z_j)/B)^(1/gamma) - 1]   (Tait; B = rho0 c0^2/gamma)
!>
!>   rho^H_ji is replaced by its odd part in (z_i - z_j) (a series to the 9th power), so
!>   that the pair term is exactly antisymmetric: sum_i V_i D_i = 0 to round-off (the
!>   Eulerian mass is conserved), at a difference from Fourtakas' form of O((rho0 g dz/B)^2)
!>   relative, below the accuracy of either form as a hydrostatic profile.
!> * a first-order-consistent pressure gradient in the bulk: the symmetric corrected
!>   gradient of Bonet & Lok (1999, Comput. Methods Appl. Mech. Engrg. 180, 97, Sec. 3.2)
!>   with the pair matrix averaged (as in the CCSPH of GPUSPH, Zago et al. 2021, Coastal
!>   Eng. 170, 104018),
!>
!>       dv_i/dt = - sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2) (L_i + L_j)/2 grad_i W_ij,
!>       L_i = M_i^-1,  M_i = sum_j V_j (x_j - x_i) (x) grad_i W_ij,
!>
!>   which conserves linear momentum (the pair force is antisymmetric) and reproduces the
!>   gradient of a linear pressure field exactly where the particles are regular. Near the
!>   free surface and the walls M_i degenerates: L_i is blended towards I by det M_i
!>   (`modern_matrices`), the uncorrected gradient there.
!>
!> sph_ac's pair loops are not touched: `modern_pairs` adds, for the same chunk of the
!> neighbour list, the diffusion term to drho/dt and the difference between the corrected
!> and the plain pressure term to dv/dt (and its work to de/dt). The loops take plain
!> array arguments and an integer(jk) j (CONTRIBUTING: vectorised gathers); the options are
!> dispatched per call, outside them.
module sph_ac_modern
  use sph_kinds, only: wp
  use sph_types, only: sph_config, sph_state, kind_fluid
  use sph_kernel, only: kernel_params
  use sph_neighbours, only: neighbour_list, chunk, jk, load_chunk
  use sph_boundary, only: bc_repulsive
  use sph_divide, only: ensure_real
  implicit none
  private

  !> Density diffusion (cfg%i_density_diffusion).
  integer, parameter, public :: ddiff_none = 0
  integer, parameter, public :: ddiff_fourtakas = 1      !< Molteni-Colagrossi + Fourtakas hydrostatic correction
  !> Pressure gradient (cfg%i_pressure_gradient).
  integer, parameter, public :: pgrad_standard = 0       !< SPHysics' symmetric form (seed Eq. 5)
  integer, parameter, public :: pgrad_corrected = 1      !< symmetric corrected gradient, free-surface fallback
  integer, parameter, public :: pgrad_difference = 2     !< corrected difference form (NCPress), surface fallback

  !> The loop-invariant constants of the modern terms.
  type, public :: modern_params
     logical :: diffusion = .false., corrected = .false., difference = .false.
     real(wp) :: dcoef = 0.0_wp     !< 2 delta h c0
     real(wp) :: eta2 = 0.0_wp      !< 0.01 h^2
     real(wp) :: hb = 0.0_wp        !< rho0 g / B (Tait), g / c0^2 (Morris)
     real(wp) :: rho0 = 0.0_wp
     real(wp) :: c(5) = 0.0_wp      !< odd binomial coefficients C(1/gamma, 1), (.., 3), .. (.., 9)
  end type modern_params

  public :: modern_setup, modern_supported, modern_matrices, modern_pairs

contains

  !> The constants of the modern terms for cfg (c0 the reference speed of sound, h the smoothing length).
  pure function modern_setup(cfg, cs0, h) result(md)
    type(sph_config), intent(in) :: cfg
    real(wp), intent(in) :: cs0, h
    type(modern_params) :: md
    real(wp) :: a
    integer :: n
    md%diffusion = (cfg%i_density_diffusion == ddiff_fourtakas)
    md%corrected = (cfg%i_pressure_gradient == pgrad_corrected)
    md%difference = (cfg%i_pressure_gradient == pgrad_difference)
    md%dcoef = 2.0_wp * cfg%delta_sph * h * cs0
    md%eta2 = 0.01_wp * h * h
    md%rho0 = cfg%rho0
    md%c = 0.0_wp
    if (cfg%i_eos == 3) then
       ! Morris: p = c0^2 (rho - rho0), so the hydrostatic rho_j - rho_i = rho0 g (z_i - z_j)/c0^2
       md%hb = cfg%g / max(cs0 * cs0, tiny(1.0_wp))
       md%c(1) = 1.0_wp
    else
       ! Tait: (1 + x)^a - 1 with a = 1/gamma; odd terms C(a, n) x^n, n = 1, 3, .., 9
       md%hb = cfg%rho0 * cfg%g / max(cfg%b_tait, tiny(1.0_wp))
       a = 1.0_wp / cfg%gamma
       md%c(1) = a
       do n = 2, 5
          md%c(n) = md%c(n - 1) * (a - real(2 * n - 3, wp)) * (a - real(2 * n - 2, wp)) &
               / real((2 * n - 2) * (2 * n - 1), wp)
       end do
    end if
  end function modern_setup

  !> '' or why cfg cannot run the modern terms.
  pure function modern_supported(cfg) result(why)
    type(sph_config), intent(in) :: cfg
    character(len=120) :: why
    why = ''
    if (cfg%i_density_diffusion /= ddiff_none .and. cfg%i_density_diffusion /= ddiff_fourtakas) then
       write (why, '(a,i0,a)') 'unknown density diffusion i_density_diffusion = ', cfg%i_density_diffusion, &
            ' (expected 0 or 1)'
    else if (cfg%i_pressure_gradient < pgrad_standard .or. cfg%i_pressure_gradient > pgrad_difference) then
       write (why, '(a,i0,a)') 'unknown pressure gradient i_pressure_gradient = ', cfg%i_pressure_gradient, &
            ' (expected 0, 1 or 2)'
    else if (cfg%i_density_diffusion == ddiff_none .and. cfg%i_pressure_gradient == pgrad_standard) then
       return
    else if (cfg%i_riemann /= 0) then
       why = 'density diffusion and the corrected pressure gradient do not combine with the Riemann solvers'
    else if (cfg%i_pressure_gradient /= pgrad_standard .and. cfg%i_kernel_correction == 2) then
       why = 'the corrected pressure gradient (i_pressure_gradient = 1, 2) replaces KGC ' &
            //'(i_kernelcorrection = 2): choose one'
    else if (cfg%i_density_diffusion == ddiff_fourtakas .and. cfg%i_eos /= 1 .and. cfg%i_eos /= 3) then
       why = 'density diffusion needs the Tait or Morris equation of state (its hydrostatic correction)'
    else if (cfg%i_density_diffusion == ddiff_fourtakas .and. .not. (cfg%delta_sph >= 0.0_wp &
         .and. cfg%delta_sph <= 1.0_wp)) then
       write (why, '(a,es12.5)') 'the density-diffusion coefficient delta_sph must lie in [0, 1], got ', cfg%delta_sph
    else if (cfg%i_pressure_gradient /= pgrad_standard .and. .not. (cfg%grad_det_lo >= 0.0_wp &
         .and. cfg%grad_det_hi > cfg%grad_det_lo)) then
       write (why, '(a,2es12.5)') 'the free-surface thresholds need 0 <= grad_det_lo < grad_det_hi, got ', &
            cfg%grad_det_lo, cfg%grad_det_hi
    end if
  end function modern_supported

  !> The corrected-gradient matrices L_i of every particle, in st%l11..l22 (the arrays of
  !> KGC, which this option excludes): M_i = sum_j V_j (x_j - x_i) (x) grad_i W_ij over the
  !> SPH neighbours (fluid and, under DBC, boundary particles), and
  !>
  !>     L_i = beta_i M_i^-1 + (1 - beta_i) I,  beta_i = clamp((det M_i - lo)/(hi - lo), 0, 1),
  !>
  !> so that particles with a truncated support (det M_i <= lo: the free surface, splashes,
  !> the rows next to a repulsive wall, whose particles are not SPH neighbours) keep the
  !> uncorrected gradient and the switch is continuous. L = I for non-fluid and inactive
  !> particles. `vol` = m/rho of every slot. `gbeta` (grown to np) receives beta_i. For the
  !> difference form (i_pressure_gradient = 2) L_i = M_i^-1 unblended where beta_i > 0: there
  !> beta_i blends the two pressure forms instead (`difference_pressure`).
  subroutine modern_matrices(cfg, st, kp, nl, vol, gbeta)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(kernel_params), intent(in) :: kp
    type(neighbour_list), intent(in) :: nl
    real(wp), intent(in) :: vol(*)
    real(wp), allocatable, intent(inout) :: gbeta(:)
    integer(jk) :: jn(chunk)
    real(wp) :: drx(chunk), drz(chunk), rr2(chunk), pw(chunk), frx(chunk), frz(chunk), inr(chunk)
    integer :: i, k, k0, kend, m
    integer(jk) :: j
    real(wp) :: vj, gxx, gxz, gzx, gzz, det, beta, lo, hi, bl
    logical :: blend

    lo = cfg%grad_det_lo; hi = cfg%grad_det_hi
    blend = (cfg%i_pressure_gradient /= pgrad_difference)
    call ensure_real(gbeta, st%np)
    !$omp parallel do schedule(dynamic, 64) private(jn, drx, drz, rr2, pw, frx, frz, inr) &
    !$omp private(k, k0, kend, m, j, vj, gxx, gxz, gzx, gzz, det, beta, bl)
    do i = 1, st%np
       st%l11(i) = 1.0_wp; st%l12(i) = 0.0_wp; st%l21(i) = 0.0_wp; st%l22(i) = 1.0_wp
       gbeta(i) = 0.0_wp
       if (st%kind(i) /= kind_fluid .or. st%iflag(i) == 0) cycle
       gxx = 0.0_wp; gxz = 0.0_wp; gzx = 0.0_wp; gzz = 0.0_wp
       kend = nl%first(i + 1) - 1
       if (cfg%ibc == bc_repulsive) kend = nl%first(i) + nl%nfl(i) - 1
       do k0 = nl%first(i), kend, chunk
          m = min(chunk, kend - k0 + 1)
          call load_chunk(nl, kp, st%x, st%z, i, k0, m, jn, drx, drz, rr2, pw, frx, frz, inr)
          !$omp simd private(j, vj) reduction(+:gxx, gxz, gzx, gzz)
          do k = 1, m
             j = jn(k)
             vj = vol(j)
             ! M_ab = sum V_j (x_j - x_i)_a (grad_i W)_b, x_j - x_i = -(drx, drz); the same
             ! matrix as sph_gradients::kgc_matrices (there named G, transposed)
             gxx = gxx - vj * drx(k) * frx(k)
             gxz = gxz - vj * drz(k) * frx(k)
             gzx = gzx - vj * drx(k) * frz(k)
             gzz = gzz - vj * drz(k) * frz(k)
          end do
       end do
       det = gxx * gzz - gxz * gzx
       beta = min(max((det - lo) / (hi - lo), 0.0_wp), 1.0_wp)
       gbeta(i) = beta
       if (beta > 0.0_wp) then
          bl = 1.0_wp
          if (blend) bl = beta
          ! L grad W with (L grad W)_b = sum_a L_ba (grad W)_a, inverse of G_ba = gxx, gxz; gzx, gzz
          st%l11(i) = bl * gzz / det + (1.0_wp - bl)
          st%l12(i) = -bl * gxz / det
          st%l21(i) = -bl * gzx / det
          st%l22(i) = bl * gxx / det + (1.0_wp - bl)
       end if
    end do
    !$omp end parallel do
  end subroutine modern_matrices

  !> The modern terms of fluid particle i over one chunk of its SPH neighbours (the first
  !> `mf` entries are fluid particles): adds the density diffusion to `ar` and the
  !> corrected-minus-plain pressure term to `ax`, `az` and its work to `ate`. Needs
  !> `modern_matrices` of this state for the corrected gradient.
  subroutine modern_pairs(md, i, m, mf, jn, drx, drz, rr2, frx, frz, u, w, rho, p, mass, vol, prs, &
       l11, l12, l21, l22, gbeta, ax, az, ar, ate)
    type(modern_params), intent(in) :: md
    integer, intent(in) :: i, m, mf
    integer(jk), intent(in) :: jn(chunk)
    real(wp), intent(in) :: drx(chunk), drz(chunk), rr2(chunk), frx(chunk), frz(chunk)
    real(wp), intent(in) :: u(*), w(*), rho(*), p(*), mass(*), vol(*), prs(*), l11(*), l12(*), l21(*), l22(*)
    real(wp), intent(in) :: gbeta(*)
    real(wp), intent(inout) :: ax, az, ar, ate
    if (md%corrected) call corrected_pressure(i, m, jn, frx, frz, u, w, mass, prs, l11, l12, l21, l22, &
         ax, az, ate)
    if (md%difference) then
       if (gbeta(i) > 0.0_wp) call difference_pressure(i, m, jn, frx, frz, rho, p, mass, vol, prs, &
            l11(i), l12(i), l21(i), l22(i), gbeta(i), ax, az)
    end if
    if (md%diffusion .and. mf > 0) call density_diffusion(md, i, mf, jn, drx, drz, rr2, frx, frz, rho, vol, ar)
  end subroutine modern_pairs

  !> a_i += -sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2) [(L_i + L_j)/2 - I] grad_i W_ij and the
  !> matching work 1/2 m_j (..) v_ij . [..] grad W of the thermal energy (as sph_ac's pairs).
  pure subroutine corrected_pressure(i, m, jn, frx, frz, u, w, mass, prs, l11, l12, l21, l22, ax, az, ate)
    integer, intent(in) :: i, m
    integer(jk), intent(in) :: jn(chunk)
    real(wp), intent(in) :: frx(chunk), frz(chunk)
    real(wp), intent(in) :: u(*), w(*), mass(*), prs(*), l11(*), l12(*), l21(*), l22(*)
    real(wp), intent(inout) :: ax, az, ate
    integer :: k
    integer(jk) :: j
    real(wp) :: a11, a12, a21, a22, ui, wi, prsi, fx, fz, gx, gz, cf, bx, bz, be
    ui = u(i); wi = w(i); prsi = prs(i)
    a11 = l11(i) - 2.0_wp; a12 = l12(i); a21 = l21(i); a22 = l22(i) - 2.0_wp
    bx = 0.0_wp; bz = 0.0_wp; be = 0.0_wp
    !$omp simd private(j, fx, fz, gx, gz, cf) reduction(+:bx, bz, be)
    do k = 1, m
       j = jn(k)
       fx = frx(k); fz = frz(k)
       ! [(L_i + L_j)/2 - I] grad W = 1/2 (L_i - 2I + L_j) grad W
       gx = 0.5_wp * ((a11 + l11(j)) * fx + (a12 + l12(j)) * fz)
       gz = 0.5_wp * ((a21 + l21(j)) * fx + (a22 + l22(j)) * fz)
       cf = mass(j) * (prsi + prs(j))
       bx = bx - cf * gx
       bz = bz - cf * gz
       be = be + 0.5_wp * cf * ((ui - u(j)) * gx + (wi - w(j)) * gz)
    end do
    ax = ax + bx; az = az + bz; ate = ate + be
  end subroutine corrected_pressure

  !> The corrected difference form (DualSPHysics' NCPress; wave_damping.md §5 Step B): in the
  !> bulk dv_i/dt = -(1/rho_i) sum_j V_j (p_j - p_i) L_i grad_i W_ij, exact for a linear p on any
  !> particle arrangement (L_i = M_i^-1), not momentum-conserving; blended with SPHysics'
  !> symmetric form by beta_i (1 in the bulk, 0 at the free surface, where the symmetric form
  !> stays). Adds beta_i (difference - symmetric) to a_i. The thermal-energy rate is not changed.
  pure subroutine difference_pressure(i, m, jn, frx, frz, rho, p, mass, vol, prs, l11, l12, l21, l22, &
       beta, ax, az)
    integer, intent(in) :: i, m
    integer(jk), intent(in) :: jn(chunk)
    real(wp), intent(in) :: frx(chunk), frz(chunk)
    real(wp), intent(in) :: rho(*), p(*), mass(*), vol(*), prs(*), l11, l12, l21, l22, beta
    real(wp), intent(inout) :: ax, az
    integer :: k
    integer(jk) :: j
    real(wp) :: pi_, prsi, dx_, dz_, sx, sz, cf, dp
    pi_ = p(i); prsi = prs(i)
    dx_ = 0.0_wp; dz_ = 0.0_wp; sx = 0.0_wp; sz = 0.0_wp
    !$omp simd private(j, cf, dp) reduction(+:dx_, dz_, sx, sz)
    do k = 1, m
       j = jn(k)
       dp = vol(j) * (p(j) - pi_)
       dx_ = dx_ + dp * frx(k)
       dz_ = dz_ + dp * frz(k)
       cf = mass(j) * (prsi + prs(j))
       sx = sx + cf * frx(k)
       sz = sz + cf * frz(k)
    end do
    ! -(1/rho_i) L_i (sum) + (sum m_j (..) grad W): the new form minus the one sph_ac added
    ax = ax + beta * (sx - (l11 * dx_ + l12 * dz_) / rho(i))
    az = az + beta * (sz - (l21 * dx_ + l22 * dz_) / rho(i))
  end subroutine difference_pressure

  !> ar += 2 delta h c0 sum_j (rho_j - rho_i - rho^H_ji) (x_j - x_i).grad_i W_ij / (r^2 + eta^2) V_j
  !> (Molteni & Colagrossi 2009 Eq. 13; Fourtakas et al. 2019 Eq. 22-23; see the module header),
  !> rho^H_ji = rho0 sum_n c_n x^n over odd n, x = hb (z_i - z_j). Padded entries (r = 0) add 0.
  pure subroutine density_diffusion(md, i, mf, jn, drx, drz, rr2, frx, frz, rho, vol, ar)
    type(modern_params), intent(in) :: md
    integer, intent(in) :: i, mf
    integer(jk), intent(in) :: jn(chunk)
    real(wp), intent(in) :: drx(chunk), drz(chunk), rr2(chunk), frx(chunk), frz(chunk)
    real(wp), intent(in) :: rho(*), vol(*)
    real(wp), intent(inout) :: ar
    integer :: k
    integer(jk) :: j
    real(wp) :: rhoi, x, x2, rh, c1, c3, c5, c7, c9, s
    rhoi = rho(i)
    c1 = md%c(1); c3 = md%c(2); c5 = md%c(3); c7 = md%c(4); c9 = md%c(5)
    s = 0.0_wp
    !$omp simd private(j, x, x2, rh) reduction(+:s)
    do k = 1, mf
       j = jn(k)
       x = md%hb * drz(k)
       x2 = x * x
       rh = md%rho0 * x * (c1 + x2 * (c3 + x2 * (c5 + x2 * (c7 + x2 * c9))))
       ! (x_j - x_i).grad_i W = -(drx frx + drz frz) >= 0
       s = s - (rho(j) - rhoi - rh) * (drx(k) * frx(k) + drz(k) * frz(k)) / (rr2(k) + md%eta2) * vol(j)
    end do
    ar = ar + md%dcoef * s
  end subroutine density_diffusion
end module sph_ac_modern

!> Particle shifting (issue 16 item 2; wave_damping.md §5 Step C): after every
!> time step the fluid particles are moved by a small displacement dr_i that
!> evens out their spacing, with a free-surface treatment, a cap, and (option
!> shifting_ale) the ALE corrections of density and velocity.
!>
!> Shift (Fickian diffusion of the particle concentration C, Lind et al. 2012,
!> J. Comput. Phys. 231, Eq. 19-22, with the diffusion coefficient of Skillen et al.
!> 2013, Comput. Methods Appl. Mech. Engrg. 265, Eq. 27):
!>
!>     dr_i = -D_i sum_j [1 + R (W_ij / W(dx))^n] grad_i W_ij V_j,   D_i = A h |u_i| dt,
!>
!> V_j = m_j / rho_j, A = shift_a (2), R = shift_r (0.2), n = shift_n (4): the
!> Lind et al. (2012) anti-clustering term, which makes the shift grow as two
!> particles approach (W_ij -> W(0)) even where the concentration gradient of
!> the pair cancels. The sum runs over the SPH neighbours of the rates (fluid and,
!> under DBC, boundary particles; fluid only for repulsive walls).
!>
!> Free surface (Lind et al. 2012 §3.3; the near-surface band of Sun et al. 2017,
!> Comput. Phys. Commun. 215, §2.3): the divergence of position
!> div r_i = -sum_j r_ij . grad_i W_ij V_j is 2 in a full 2-D support and about 1 at
!> a free surface. A particle with div r_i < shift_fs (1.5) is a surface
!> particle, one with div r_i < shift_fs/2 an isolated (splash) particle; a
!> particle is in the near-surface band when it is a surface particle or has a
!> surface particle within 2h. Isolated particles are not shifted; in the band
!> the normal component is removed, dr_i <- (I - n_i n_i) dr_i, with the outward
!> normal n_i = -grad C_i / |grad C_i|, grad C_i = sum_j grad_i W_ij V_j. Walls: a
!> particle with boundary particles within 2h (either boundary condition) is not shifted
!> towards them: where dr_i . w_i > 0, with w_i the unit vector of sum_(j boundary)
!> grad_i W_ij V_j (pointing to the walls), that component is removed. (The two layers
!> of dynamic boundary particles are thinner than the support, so without this the
!> truncated support pushes the fluid into the walls: measured in the hydrostatic tank,
!> a pressure gradient 6.5 % above rho0 g.) The cap:
!> |dr_i| <= shift_max dx (0.1 dx; δ+-SPH keeps shifts to 0.1-0.2 dx).
!>
!> ALE corrections (shifting_ale): moving a particle by dr_i in the step dt is an
!> arbitrary-Lagrangian-Eulerian transport with the shifting velocity du_i = dr_i/dt,
!> whose corrections in the quasi-Lagrangian equations of Sun et al. (2019,
!> Comput. Methods Appl. Mech. Engrg. 348, Eq. 9) and Antuono et al. (2021,
!> J. Comput. Phys. 434, δ-ALE-SPH) are
!>
!>     drho/dt += div(rho du) - rho div(du)                  = du . grad rho
!>     du/dt   += [div(rho u (x) du) - u div(rho du)] / rho  = (du . grad) u
!>
!> Both are included, integrated over the step in the combined non-conservative
!> form, i.e. as the first-order Taylor correction of Lind et al. (2012, Eq. 23):
!> rho_i += dr_i . grad rho_i, u_i += (dr_i . grad) u_i, with the gradients
!> grad f_i = sum_j (f_j - f_i) grad_i W_ij V_j of the same pass (before the shift).
!> Not included: the conservative flux form of those terms (so the ALE velocity
!> correction changes the total momentum at second order in dr) and the
!> shifting contribution to the energy equation of the thermal EoS. With
!> shifting_plain only the positions move (Sun et al. 2017's δ+-SPH, which
!> neglects the ALE terms): mass and momentum are then unchanged exactly.
!>
!> Energy: the shift changes E = Ek + Ep + Eel; with the energy budget on, that
!> jump is the budget's term `shift` (sph_budget::bt_shift).
!>
!> Every pass is gather-only over the neighbour list (sph_neighbours): each
!> particle writes only its own values, so the result does not depend on the
!> thread count; the budget sum is a serial loop over the particles.
module sph_shift
  use sph_kinds, only: wp, err_ok, err_setup
  use sph_types, only: sph_config, sph_state, kind_fluid
  use sph_kernel, only: kernel_params, kernel_eval
  use sph_neighbours, only: neighbour_list, chunk, jk, load_chunk, min_image
  use sph_divide, only: ensure_real, ensure_int
  use sph_eos, only: eos_point
  use sph_budget, only: budget_work, bt_shift, elastic_energy
  use sph_gradients, only: sph_end
  implicit none
  private

  !> i_shifting: the option codes (pysph_driver.options.Shifting).
  integer, parameter, public :: shifting_off = 0
  integer, parameter, public :: shifting_ale = 1    !< shift with the ALE corrections of rho and u
  integer, parameter, public :: shifting_plain = 2  !< shift the positions only (δ+-SPH, Sun et al. 2017)

  !> Per-particle scratch of the shifting passes (slot order), grown only.
  type, public :: shift_work
     real(wp), allocatable :: vol(:)            !< m/rho
     real(wp), allocatable :: sx(:), sz(:)      !< the shift dr_i [m]
     real(wp), allocatable :: nx(:), nz(:)      !< outward unit normal (0 where undefined)
     real(wp), allocatable :: wx(:), wz(:)      !< unit vector towards the walls within 2h (0: none)
     real(wp), allocatable :: divr(:)           !< div r
     real(wp), allocatable :: grx(:), grz(:)    !< grad rho
     real(wp), allocatable :: gux(:), guz(:), gwx(:), gwz(:)  !< grad u, grad w
     real(wp), allocatable :: de(:)             !< energy change of the shift (budget)
     integer, allocatable :: flag(:)            !< 0 bulk, 1 surface, 2 isolated, 3 band (after pass 2)
  end type shift_work

  public :: shift_supported, shift_particles

contains

  !> Whether shifting can run with cfg: '' or the reason why not.
  pure function shift_supported(cfg) result(why)
    type(sph_config), intent(in) :: cfg
    character(len=120) :: why
    why = ''
    if (cfg%i_shifting == shifting_off) return
    if (cfg%i_shifting /= shifting_ale .and. cfg%i_shifting /= shifting_plain) then
       write (why, '(a,i0,a)') 'unknown particle shifting i_shifting = ', cfg%i_shifting, ' (expected 0, 1 or 2)'
    else if (cfg%i_riemann /= 0) then
       why = 'particle shifting is not available with the Riemann solvers (i_riemann /= 0)'
    else if (.not. (cfg%shift_a >= 0.0_wp .and. cfg%shift_a < huge(1.0_wp))) then
       write (why, '(a,es12.5)') 'the shifting coefficient shift_a must be >= 0, got ', cfg%shift_a
    else if (.not. (cfg%shift_r >= 0.0_wp .and. cfg%shift_r < huge(1.0_wp))) then
       write (why, '(a,es12.5)') 'the anti-clustering coefficient shift_r must be >= 0, got ', cfg%shift_r
    else if (cfg%shift_n < 1 .or. cfg%shift_n > 16) then
       write (why, '(a,i0)') 'the anti-clustering exponent shift_n must lie in 1..16, got ', cfg%shift_n
    else if (.not. (cfg%shift_max >= 0.0_wp .and. cfg%shift_max <= 1.0_wp)) then
       write (why, '(a,es12.5)') 'the shift cap shift_max must lie in [0, 1] (a fraction of dx), got ', &
            cfg%shift_max
    else if (.not. (cfg%shift_fs >= 0.0_wp .and. cfg%shift_fs <= 2.0_wp)) then
       write (why, '(a,es12.5)') 'the free-surface threshold shift_fs of div r must lie in [0, 2], got ', &
            cfg%shift_fs
    end if
  end function shift_supported

  !> Shift the active fluid particles for a step of length dt (module header).
  !> The neighbour list must be valid for the current positions. With a budget
  !> (`budget` true), the change of E is added to bg%work(bt_shift).
  subroutine shift_particles(cfg, st, kp, nl, sw, dt, budget, bg, ierr, errmsg)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(kernel_params), intent(in) :: kp
    type(neighbour_list), intent(in) :: nl
    type(shift_work), intent(inout) :: sw
    real(wp), intent(in) :: dt
    logical, intent(in) :: budget
    type(budget_work), intent(inout) :: bg
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    integer :: i, np
    real(wp) :: total

    ierr = err_ok
    if (.not. nl%valid .or. nl%n /= st%np) then
       ierr = err_setup
       errmsg = 'particle shifting: the neighbour list is not valid for the current positions'
       return
    end if
    np = st%np
    call grow(sw, np)
    !$omp parallel do schedule(static)
    do i = 1, np
       sw%vol(i) = st%mass(i) / st%rho(i)
    end do
    !$omp end parallel do
    call shift_sums(cfg, st, kp, nl, sw, dt)
    call shift_limit(cfg, st, nl, kp%h, sw)
    call shift_apply(cfg, st, sw, budget)
    if (budget) then
       total = 0.0_wp
       do i = 1, np
          total = total + sw%de(i)
       end do
       bg%work(bt_shift) = bg%work(bt_shift) + total
    end if
  end subroutine shift_particles

  subroutine grow(sw, n)
    type(shift_work), intent(inout) :: sw
    integer, intent(in) :: n
    call ensure_real(sw%vol, n)
    call ensure_real(sw%sx, n)
    call ensure_real(sw%sz, n)
    call ensure_real(sw%nx, n)
    call ensure_real(sw%nz, n)
    call ensure_real(sw%wx, n)
    call ensure_real(sw%wz, n)
    call ensure_real(sw%divr, n)
    call ensure_real(sw%grx, n)
    call ensure_real(sw%grz, n)
    call ensure_real(sw%gux, n)
    call ensure_real(sw%guz, n)
    call ensure_real(sw%gwx, n)
    call ensure_real(sw%gwz, n)
    call ensure_real(sw%de, n)
    call ensure_int(sw%flag, n)
  end subroutine grow

  !> Pass 1: the raw shift, div r, the outward normal, the surface flag and the
  !> gradients of rho, u and w of every active fluid particle (zero elsewhere).
  subroutine shift_sums(cfg, st, kp, nl, sw, dt)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(in) :: st
    type(kernel_params), intent(in) :: kp
    type(neighbour_list), intent(in) :: nl
    type(shift_work), intent(inout) :: sw
    real(wp), intent(in) :: dt
    integer(jk) :: jn(chunk)
    real(wp) :: drx(chunk), drz(chunk), rr2(chunk), pw(chunk), frx(chunk), frz(chunk), inr(chunk)
    integer :: i, k, k0, kend, m, nexp
    integer(jk) :: j
    real(wp) :: vj, fij, gcx, gcz, ssx, ssz, dv, grx, grz, gux, guz, gwx, gwz
    real(wp) :: wdx, gx, gz, inv_wdx, r, d, gn, fs, bwx, bwz

    call kernel_eval(kp, cfg%dx, 0.0_wp, cfg%dx * cfg%dx, wdx, gx, gz)
    inv_wdx = 0.0_wp
    if (wdx > 0.0_wp) inv_wdx = 1.0_wp / wdx
    r = cfg%shift_r
    nexp = cfg%shift_n
    fs = cfg%shift_fs
    !$omp parallel do schedule(dynamic, 64) private(jn, drx, drz, rr2, pw, frx, frz, inr) &
    !$omp private(k, k0, kend, m, j, vj, fij, gcx, gcz, ssx, ssz, dv, grx, grz, gux, guz, gwx, gwz, d, gn) &
    !$omp private(bwx, bwz)
    do i = 1, st%np
       sw%sx(i) = 0.0_wp; sw%sz(i) = 0.0_wp; sw%nx(i) = 0.0_wp; sw%nz(i) = 0.0_wp
       sw%wx(i) = 0.0_wp; sw%wz(i) = 0.0_wp
       sw%divr(i) = 0.0_wp; sw%flag(i) = 0
       sw%grx(i) = 0.0_wp; sw%grz(i) = 0.0_wp
       sw%gux(i) = 0.0_wp; sw%guz(i) = 0.0_wp; sw%gwx(i) = 0.0_wp; sw%gwz(i) = 0.0_wp
       if (st%kind(i) /= kind_fluid .or. st%iflag(i) == 0) cycle
       gcx = 0.0_wp; gcz = 0.0_wp; ssx = 0.0_wp; ssz = 0.0_wp; dv = 0.0_wp
       grx = 0.0_wp; grz = 0.0_wp; gux = 0.0_wp; guz = 0.0_wp; gwx = 0.0_wp; gwz = 0.0_wp
       kend = sph_end(cfg, nl, i)
       do k0 = nl%first(i), kend, chunk
          m = min(chunk, kend - k0 + 1)
          call load_chunk(nl, kp, st%x, st%z, i, k0, m, jn, drx, drz, rr2, pw, frx, frz, inr)
          !$omp simd private(j, vj, fij) reduction(+:gcx, gcz, ssx, ssz, dv, grx, grz, gux, guz, gwx, gwz)
          do k = 1, m
             j = jn(k)
             vj = sw%vol(j)
             ! Lind et al. (2012) anti-clustering factor 1 + R (W_ij/W(dx))^n
             fij = 1.0_wp + r * (pw(k) * inv_wdx)**nexp
             gcx = gcx + vj * frx(k)
             gcz = gcz + vj * frz(k)
             ssx = ssx + vj * fij * frx(k)
             ssz = ssz + vj * fij * frz(k)
             ! div r = sum_j (r_j - r_i) . grad_i W V_j, r_j - r_i = -(drx, drz)
             dv = dv - vj * (drx(k) * frx(k) + drz(k) * frz(k))
             grx = grx + vj * (st%rho(j) - st%rho(i)) * frx(k)
             grz = grz + vj * (st%rho(j) - st%rho(i)) * frz(k)
             gux = gux + vj * (st%u(j) - st%u(i)) * frx(k)
             guz = guz + vj * (st%u(j) - st%u(i)) * frz(k)
             gwx = gwx + vj * (st%w(j) - st%w(i)) * frx(k)
             gwz = gwz + vj * (st%w(j) - st%w(i)) * frz(k)
          end do
       end do
       ! the direction of the walls: sum of grad_i W V_j over the boundary neighbours (every
       ! boundary particle within 2h, for both boundary conditions; grad_i W_ij points to j)
       bwx = 0.0_wp; bwz = 0.0_wp
       do k0 = nl%first(i) + nl%nfl(i), nl%first(i + 1) - 1, chunk
          m = min(chunk, nl%first(i + 1) - k0)
          call load_chunk(nl, kp, st%x, st%z, i, k0, m, jn, drx, drz, rr2, pw, frx, frz, inr)
          !$omp simd private(j, vj) reduction(+:bwx, bwz)
          do k = 1, m
             j = jn(k)
             vj = sw%vol(j)
             bwx = bwx + vj * frx(k)
             bwz = bwz + vj * frz(k)
          end do
       end do
       gn = sqrt(bwx * bwx + bwz * bwz)
       sw%wx(i) = 0.0_wp; sw%wz(i) = 0.0_wp
       if (gn > 0.0_wp) then
          sw%wx(i) = bwx / gn
          sw%wz(i) = bwz / gn
       end if
       ! D_i = A h |u_i| dt (Skillen et al. 2013)
       d = cfg%shift_a * kp%h * sqrt(st%u(i)**2 + st%w(i)**2) * dt
       sw%sx(i) = -d * ssx
       sw%sz(i) = -d * ssz
       gn = sqrt(gcx * gcx + gcz * gcz)
       if (gn > 0.0_wp) then
          sw%nx(i) = -gcx / gn
          sw%nz(i) = -gcz / gn
       end if
       sw%divr(i) = dv
       if (dv < 0.5_wp * fs) then
          sw%flag(i) = 2
       else if (dv < fs) then
          sw%flag(i) = 1
       end if
       sw%grx(i) = grx; sw%grz(i) = grz
       sw%gux(i) = gux; sw%guz(i) = guz; sw%gwx(i) = gwx; sw%gwz(i) = gwz
    end do
    !$omp end parallel do
  end subroutine shift_sums

  !> Pass 2: the free-surface treatment and the cap. A particle with a surface
  !> particle (flag 1) within 2h, or itself one, is in the near-surface band
  !> (flag 3): its shift loses the normal component; an isolated particle
  !> (flag 2, which also counts as a surface particle for its neighbours) is
  !> not shifted. The band decision is kept in `de` (0/1) until every particle
  !> has read the flags of pass 1.
  subroutine shift_limit(cfg, st, nl, h, sw)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(neighbour_list), intent(in) :: nl
    real(wp), intent(in) :: h
    type(shift_work), intent(inout) :: sw
    integer :: i, k, j
    real(wp) :: four_h2, ddx, ddz, sn, smax, s2, fac
    logical :: near

    four_h2 = 4.0_wp * h * h
    smax = cfg%shift_max * cfg%dx
    ! the band decision of every particle from the flags of pass 1, into de (as 0/1)
    !$omp parallel do schedule(dynamic, 64) private(k, j, ddx, ddz, near)
    do i = 1, st%np
       sw%de(i) = 0.0_wp
       if (st%kind(i) /= kind_fluid .or. st%iflag(i) == 0) cycle
       near = (sw%flag(i) == 1)
       if (.not. near) then
          do k = nl%first(i), nl%first(i) + nl%nfl(i) - 1
             j = nl%j(k)
             if (sw%flag(j) /= 1 .and. sw%flag(j) /= 2) cycle
             ddx = min_image(st%x(i) - st%x(j), nl%lx, nl%half_lx)
             ddz = st%z(i) - st%z(j)
             if (ddx * ddx + ddz * ddz < four_h2) then
                near = .true.
                exit
             end if
          end do
       end if
       if (near) sw%de(i) = 1.0_wp
    end do
    !$omp end parallel do
    !$omp parallel do schedule(static) private(sn, s2, fac)
    do i = 1, st%np
       if (st%kind(i) /= kind_fluid .or. st%iflag(i) == 0) cycle
       if (sw%flag(i) == 2) then
          sw%sx(i) = 0.0_wp; sw%sz(i) = 0.0_wp
          cycle
       end if
       if (sw%de(i) > 0.0_wp) then
          sw%flag(i) = 3
          sn = sw%sx(i) * sw%nx(i) + sw%sz(i) * sw%nz(i)
          sw%sx(i) = sw%sx(i) - sn * sw%nx(i)
          sw%sz(i) = sw%sz(i) - sn * sw%nz(i)
       end if
       ! no shift into a wall: the component towards the walls within 2h is removed
       sn = sw%sx(i) * sw%wx(i) + sw%sz(i) * sw%wz(i)
       if (sn > 0.0_wp) then
          sw%sx(i) = sw%sx(i) - sn * sw%wx(i)
          sw%sz(i) = sw%sz(i) - sn * sw%wz(i)
       end if
       s2 = sw%sx(i)**2 + sw%sz(i)**2
       if (s2 > smax * smax) then
          fac = smax / sqrt(s2)
          sw%sx(i) = fac * sw%sx(i)
          sw%sz(i) = fac * sw%sz(i)
       end if
    end do
    !$omp end parallel do
  end subroutine shift_limit

  !> Move the particles by their shifts; with shifting_ale correct rho, u and w to
  !> first order (module header), then the EoS. de(i): the particle's change of
  !> Ek + Ep + Eel when `budget`.
  subroutine shift_apply(cfg, st, sw, budget)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(shift_work), intent(inout) :: sw
    logical, intent(in) :: budget
    integer :: i
    real(wp) :: sx, sz, rho_new, u_new, w_new, dek, deel
    logical :: ale

    ale = (cfg%i_shifting == shifting_ale)
    !$omp parallel do schedule(static) private(sx, sz, rho_new, u_new, w_new, dek, deel)
    do i = 1, st%np
       sw%de(i) = 0.0_wp
       if (st%kind(i) /= kind_fluid .or. st%iflag(i) == 0) cycle
       sx = sw%sx(i); sz = sw%sz(i)
       st%x(i) = st%x(i) + sx
       st%z(i) = st%z(i) + sz
       dek = 0.0_wp; deel = 0.0_wp
       if (ale) then
          rho_new = st%rho(i) + sx * sw%grx(i) + sz * sw%grz(i)
          u_new = st%u(i) + sx * sw%gux(i) + sz * sw%guz(i)
          w_new = st%w(i) + sx * sw%gwx(i) + sz * sw%gwz(i)
          if (budget) then
             ! (a^2 - b^2)/2 = (a - b)(a + b)/2 keeps the digits of a small change
             dek = 0.5_wp * ((u_new - st%u(i)) * (u_new + st%u(i)) + (w_new - st%w(i)) * (w_new + st%w(i)))
             deel = elastic_energy(cfg%i_eos, rho_new, cfg%b_tait, cfg%rho0, cfg%gamma, st%cs0) &
                  - elastic_energy(cfg%i_eos, st%rho(i), cfg%b_tait, cfg%rho0, cfg%gamma, st%cs0)
          end if
          st%rho(i) = rho_new; st%u(i) = u_new; st%w(i) = w_new
          call eos_point(cfg%i_eos, st%rho(i), st%te(i), cfg%b_tait, cfg%rho0, cfg%gamma, st%cs0, &
               st%p(i), st%cs(i))
       end if
       if (budget) sw%de(i) = st%mass(i) * (dek + cfg%g * sz + deel)
    end do
    !$omp end parallel do
  end subroutine shift_apply
end module sph_shift

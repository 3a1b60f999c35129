!> Full-list gather against a symmetric half list (pair pass + fixed-order gather pass),
!> the laminar + SPS pair terms of sph_ac's `laminar_pairs` with the quadratic kernel of
!> `load_chunk`, on a jittered lattice of SF2005's density of neighbours (2h = 2.5 dx,
!> list radius 1.1 * 2h: ~22 list entries, ~19 inside 2h per particle, as measured on
!> SF2005). A stand-alone measurement for docs/benchmarks.md (issue 11), not product code.
!>
!> full:  per particle i, its list (padded to 4 with i itself): kernel and pair terms
!>        from i's side, sums in registers (what sph_ac does now).
!> half:  pass 1 over the pairs j > i of each i (each pair once, sections padded to 4):
!>        kernel, then the 12 record values of both sides (i's with m_j, v_j; j's with
!>        m_i, v_i); i's record is stored at its own list position (contiguous: each
!>        section of the full list is ordered [j < i][j > i, padded]), j's at the
!>        mirror position in j's section (a scatter: every record slot belongs to one
!>        pair, so there are no races). Pass 2: each particle sums its section's records
!>        in list order (contiguous, vectorised): the same order for any thread count.
!>
!> half2: the same pass 1 with j's record stored at the pair's own position too (a second
!>        buffer, contiguous: AVX2 has no scatter, so `half` leaves pass 1 scalar); pass 2
!>        then reads i's forward records contiguously and its backward ones through an
!>        index (emulated gathers), [j < i] first.
!>
!> blocked: blocks of bsize consecutive slots (cell order); a block's internal pairs
!>        once as in half2, its records touched only while the block is processed (they
!>        stay in cache); the pairs that cross a block edge from each side, full style.
!>        Each particle: external entries, backward records, forward records.
!>
!> fused: the full gather with the kernel computed in the pair loop (no chunk arrays); and
!>        the same with one division for the kernel's 1/r and the pair terms'
!>        1/((r^2 + eta^2)(rho_i + rho_j)).
!>
!> Arguments: repetitions [nx nz [bsize]] (default 20, 100 x 50 particles, 256).
!> Prints both sums' largest difference (round-off), the CPU time of each variant and,
!> under callgrind (run.sh), the instructions per particle of each pass.
program half_list
  use, intrinsic :: iso_fortran_env, only: wp => real64, jk => int64
  implicit none
  integer, parameter :: nv = 12
  integer :: nx = 100, nz = 50, np
  real(wp), parameter :: dx = 0.02_wp, h = 1.25_wp * dx, rc = 1.1_wp * 2.0_wp * h
  real(wp), parameter :: pi = 3.141592653589793_wp
  real(wp), allocatable :: x(:), z(:), u(:), w(:), rho(:), mass(:), vol(:), prs(:), sxx(:), sxz(:), szz(:)
  real(wp), allocatable :: sa(:, :), sb(:, :), sc(:, :)
  real(wp) :: a, ih, four_h2, eta2, four_nu, t0, t1, ta, tb, dmax, rnd
  integer, allocatable :: first(:), nbk(:), lj(:), hfirst(:), lat(:), slot(:)
  ! the blocked variant: external entries (full style), internal pairs once
  integer :: bsize = 256, nblk
  integer, allocatable :: efirst(:), ifirst(:), bfirst(:)
  integer(jk), allocatable :: ej(:), ij(:), iback(:)
  real(wp), allocatable :: bri(:, :), brj(:, :), sd(:, :)
  real(wp) :: td, te, tf, dfused
  real(wp), allocatable :: se(:, :), sf(:, :)
  integer(jk), allocatable :: hj(:), hpos(:), hmir(:), back(:)
  real(wp), allocatable :: rec(:, :), reci(:, :), recj(:, :)
  real(wp) :: tc
  integer :: i, ix, iz, rep, nrep, ntot, nhalf
  character(len=16) :: arg

  nrep = 20
  if (command_argument_count() > 0) then
     call get_command_argument(1, arg)
     read (arg, *) nrep
  end if
  if (command_argument_count() > 2) then
     call get_command_argument(2, arg)
     read (arg, *) nx
     call get_command_argument(3, arg)
     read (arg, *) nz
  end if
  np = nx * nz
  allocate (x(np), z(np), u(np), w(np), rho(np), mass(np), vol(np), prs(np), sxx(np), sxz(np), szz(np))
  allocate (sa(nv, np), sb(nv, np), sc(nv, np), sd(nv, np), se(nv, np), sf(nv, np))
  if (command_argument_count() > 3) then
     call get_command_argument(4, arg)
     read (arg, *) bsize
  end if
  a = 1.5_wp / (pi * h * h); ih = 1.0_wp / h; four_h2 = 4.0_wp * h * h
  eta2 = 0.01_wp * h * h; four_nu = 4.0e-6_wp
  call random_seed(put=[(12345 + i, i = 1, 64)])
  do iz = 1, nz
     do ix = 1, nx
        i = ix + (iz - 1) * nx
        call random_number(rnd); x(i) = (ix + 0.2_wp * (rnd - 0.5_wp)) * dx
        call random_number(rnd); z(i) = (iz + 0.2_wp * (rnd - 0.5_wp)) * dx
        call random_number(rnd); u(i) = 0.3_wp * sin(3.0_wp * x(i)) + 0.01_wp * rnd
        call random_number(rnd); w(i) = 0.2_wp * cos(5.0_wp * z(i)) + 0.01_wp * rnd
        call random_number(rnd); rho(i) = 1000.0_wp + 5.0_wp * rnd
        mass(i) = 1000.0_wp * dx * dx
        vol(i) = mass(i) / rho(i)
        prs(i) = 9.81_wp * 1000.0_wp * (1.0_wp - z(i)) / rho(i)**2
        call random_number(rnd); sxx(i) = 1.0e-4_wp * rnd
        call random_number(rnd); sxz(i) = 1.0e-4_wp * (rnd - 0.5_wp)
        call random_number(rnd); szz(i) = 1.0e-4_wp * rnd
     end do
  end do
  call cell_order()
  call build_lists()
  call build_blocked()
  write (*, '(a,i0,a,f6.2,a,f6.2,a,f6.2)') 'blocks of ', bsize, ': external entries per particle ', &
       real(efirst(np + 1) - 1, wp) / np, ', internal pairs ', real(ifirst(np + 1) - 1, wp) / np, &
       ', internal backward entries ', real(bfirst(np + 1) - 1, wp) / np
  write (*, '(a,i0,a,f6.2,a,f6.2)') 'particles ', np, ', full entries per particle ', &
       real(ntot, wp) / np, ', half entries per particle ', real(nhalf, wp) / np

  ta = huge(1.0_wp); tb = huge(1.0_wp); tc = huge(1.0_wp); td = huge(1.0_wp); te = huge(1.0_wp); tf = huge(1.0_wp)
  do rep = 1, nrep
     call cpu_time(t0)
     call full_gather(sa)
     call cpu_time(t1)
     ta = min(ta, t1 - t0)
     call cpu_time(t0)
     call pair_pass()
     call gather_pass(sb)
     call cpu_time(t1)
     tb = min(tb, t1 - t0)
     call cpu_time(t0)
     call pair_pass2()
     call gather_pass2(sc)
     call cpu_time(t1)
     tc = min(tc, t1 - t0)
     call cpu_time(t0)
     call blocked(sd)
     call cpu_time(t1)
     td = min(td, t1 - t0)
     call cpu_time(t0)
     call full_fused(se, .false.)
     call cpu_time(t1)
     te = min(te, t1 - t0)
     call cpu_time(t0)
     call full_fused(sf, .true.)
     call cpu_time(t1)
     tf = min(tf, t1 - t0)
  end do
  dmax = 0.0_wp
  do i = 1, nv
     dmax = max(dmax, max(maxval(abs(sa(i, :) - sb(i, :))), maxval(abs(sa(i, :) - sc(i, :))), &
          maxval(abs(sa(i, :) - sd(i, :)))) / max(maxval(abs(sa(i, :))), tiny(1.0_wp)))
  end do
  dfused = 0.0_wp
  do i = 1, nv
     dfused = max(dfused, max(maxval(abs(sa(i, :) - se(i, :))), maxval(abs(sa(i, :) - sf(i, :)))) &
          / max(maxval(abs(sa(i, :))), tiny(1.0_wp)))
  end do
  write (*, '(a,es9.2,a,f8.2,a,f8.2)') 'fused: largest difference ', dfused, '; CPU ns per particle: fused ', &
       1.0e9_wp * te / np, ', fused with one division ', 1.0e9_wp * tf / np
  write (*, '(a,es9.2)') 'largest difference full - (half, half2, blocked), relative to the largest |sum| of each sum: ', dmax
  write (*, '(a,f8.2,a,f8.2,a,f8.2,a,i0,a,f8.2,a)') 'CPU ns per particle (best of the repetitions): full ', &
       1.0e9_wp * ta / np, ', half ', 1.0e9_wp * tb / np, ', half2 ', 1.0e9_wp * tc / np, ', blocked(', bsize, ') ', &
       1.0e9_wp * td / np, ' (noisy on a loaded machine)'

contains

  !> Full list (sections [j < i][j > i], the second padded to 4 with i), half list
  !> (the j > i part, the same padding) with each half entry's position in i's and j's sections.
  subroutine build_lists()
    integer :: ii, jj, ddx, ddz, nb, nf, k, p, q, ixx, izz
    integer, allocatable :: cnt(:)
    allocate (first(np + 1), nbk(np), hfirst(np + 1), cnt(np))
    ! pass 1: counts
    do ii = 1, np
       nb = 0; nf = 0
       ixx = mod(lat(ii) - 1, nx) + 1; izz = (lat(ii) - 1) / nx + 1
       do ddz = -3, 3
          do ddx = -3, 3
             if (ixx + ddx < 1 .or. ixx + ddx > nx .or. izz + ddz < 1 .or. izz + ddz > nz) cycle
             jj = slot(lat(ii) + ddx + ddz * nx)
             if (jj == ii) cycle
             if ((x(ii) - x(jj))**2 + (z(ii) - z(jj))**2 >= rc * rc) cycle
             if (jj < ii) then
                nb = nb + 1
             else
                nf = nf + 1
             end if
          end do
       end do
       nbk(ii) = nb
       cnt(ii) = ((nf + 3) / 4) * 4
    end do
    first(1) = 1; hfirst(1) = 1
    do ii = 1, np
       first(ii + 1) = first(ii) + nbk(ii) + cnt(ii)
       hfirst(ii + 1) = hfirst(ii) + cnt(ii)
    end do
    ntot = first(np + 1) - 1; nhalf = hfirst(np + 1) - 1
    allocate (lj(ntot), hj(nhalf), hpos(nhalf), hmir(nhalf), rec(ntot + 1, nv), back(ntot))
    allocate (reci(nhalf, nv), recj(nhalf, nv))
    ! pass 2: the j > i entries (the half list) and their positions; j's mirror entries
    ! go into j's backward part, in the order of the i that list them (increasing i)
    cnt = 0
    do ii = 1, np
       k = hfirst(ii)
       ixx = mod(lat(ii) - 1, nx) + 1; izz = (lat(ii) - 1) / nx + 1
       do ddz = -3, 3
          do ddx = -3, 3
             if (ixx + ddx < 1 .or. ixx + ddx > nx .or. izz + ddz < 1 .or. izz + ddz > nz) cycle
             jj = slot(lat(ii) + ddx + ddz * nx)
             if (jj <= ii) cycle
             if ((x(ii) - x(jj))**2 + (z(ii) - z(jj))**2 >= rc * rc) cycle
             p = first(ii) + nbk(ii) + (k - hfirst(ii))
             cnt(jj) = cnt(jj) + 1
             q = first(jj) + cnt(jj) - 1
             lj(p) = jj; lj(q) = ii
             hj(k) = jj; hpos(k) = p; hmir(k) = q; back(q) = k
             k = k + 1
          end do
       end do
       do while (k < hfirst(ii + 1))
          p = first(ii) + nbk(ii) + (k - hfirst(ii))
          lj(p) = ii
          hj(k) = ii; hpos(k) = p; hmir(k) = ntot + 1   ! padding: j's record goes to a spare slot
          k = k + 1
       end do
    end do
  end subroutine build_lists

  !> Quadratic kernel pair data (sph_kernel's quadratic_pair), masked.
  elemental subroutine quad(d2, w0, fac, inr)
    real(wp), intent(in) :: d2
    real(wp), intent(out) :: w0, fac, inr
    real(wp) :: r, q
    r = sqrt(d2)
    inr = merge(1.0_wp, 0.0_wp, r * ih < 2.0_wp .and. d2 < four_h2 .and. d2 >= 1.0e-18_wp)
    q = min(r * ih, 2.0_wp)
    w0 = a * (0.25_wp * q * q - q + 1.0_wp) * inr
    fac = a * ih * (0.5_wp * ih - 1.0_wp / max(r, 1.0e-9_wp)) * inr
  end subroutine quad

  !> What sph_ac does today: load_chunk then laminar_pairs, per particle.
  subroutine full_gather(s)
    real(wp), intent(out) :: s(nv, np)
    integer, parameter :: chunk = 64
    integer(jk) :: jn(chunk), j
    real(wp) :: drx(chunk), drz(chunk), rr2(chunk), pw(chunk), frx(chunk), frz(chunk), inr(chunk)
    integer :: ii, k, m, k0
    real(wp) :: ui, wi, rhoi, prsi, sxxi, sxzi, szzi, fix, fiz, dux, duz, dot, inv_r2e, mj, vj, rhoj
    real(wp) :: pterm, cf, xsph, rsum, vf, lam, sx, sz, rinv, ddx, ddz, d2, fac
    real(wp) :: ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz, vm
    !$omp parallel do schedule(dynamic, 64) private(jn, drx, drz, rr2, pw, frx, frz, inr, k, m, k0, ui, wi, &
    !$omp& rhoi, prsi, sxxi, sxzi, szzi, ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz, vm)
    do ii = 1, np
       k0 = first(ii); m = first(ii + 1) - k0
       jn(1:m) = lj(k0:k0 + m - 1)
       !$omp simd private(j, ddx, ddz, d2, fac)
       do k = 1, m
          j = jn(k)
          ddx = x(ii) - x(j); ddz = z(ii) - z(j)
          d2 = ddx * ddx + ddz * ddz
          call quad(d2, pw(k), fac, inr(k))
          drx(k) = ddx; drz(k) = ddz; rr2(k) = d2
          frx(k) = fac * ddx; frz(k) = fac * ddz
       end do
       ui = u(ii); wi = w(ii); rhoi = rho(ii); prsi = prs(ii)
       sxxi = sxx(ii); sxzi = sxz(ii); szzi = szz(ii)
       ax = 0; az = 0; ar = 0; ate = 0; uxs = 0; wxs = 0; wsum = 0; gxx = 0; gxz = 0; gzx = 0; gzz = 0
       vm = -huge(1.0_wp)
       !$omp simd private(j, fix, fiz, dux, duz, dot, inv_r2e, mj, vj, rhoj, pterm, cf, xsph, rsum, &
       !$omp& vf, lam, sx, sz, rinv) reduction(+:ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz) &
       !$omp& reduction(max:vm)
       do k = 1, m
          j = jn(k)
          fix = frx(k); fiz = frz(k)
          dux = ui - u(j); duz = wi - w(j)
          rhoj = rho(j)
          rinv = 1.0_wp / ((rr2(k) + eta2) * (rhoi + rhoj))
          inv_r2e = rinv * (rhoi + rhoj)
          rsum = rinv * (rr2(k) + eta2)
          dot = drx(k) * dux + drz(k) * duz
          vm = max(vm, merge(dot * inv_r2e, -huge(1.0_wp), inr(k) > 0.0_wp))
          mj = mass(j); vj = vol(j)
          vf = dux * fix + duz * fiz
          ar = ar + mj * vf
          pterm = prsi + prs(j)
          cf = mj * pterm
          ax = ax - cf * fix
          az = az - cf * fiz
          ate = ate + 0.5_wp * mj * pterm * vf
          lam = mj * four_nu * rsum * (drx(k) * fix + drz(k) * fiz) * inv_r2e
          ax = ax + lam * dux
          az = az + lam * duz
          sx = (sxxi + sxx(j)) * fix + (sxzi + sxz(j)) * fiz
          sz = (sxzi + sxz(j)) * fix + (szzi + szz(j)) * fiz
          ax = ax + mj * sx
          az = az + mj * sz
          xsph = 2.0_wp * pw(k) * rsum
          uxs = uxs - mj * dux * xsph
          wxs = wxs - mj * duz * xsph
          wsum = wsum + vj * pw(k)
          gxx = gxx - vj * dux * fix
          gxz = gxz - vj * dux * fiz
          gzx = gzx - vj * duz * fix
          gzz = gzz - vj * duz * fiz
       end do
       s(:, ii) = [ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz, vm]
    end do
    !$omp end parallel do
  end subroutine full_gather

  !> Pass 1: every pair once; both sides' records.
  subroutine pair_pass()
    integer(jk) :: j, p, q
    integer :: ii, k
    real(wp) :: ui, wi, rhoi, prsi, sxxi, sxzi, szzi, mi, vi, fix, fiz, dux, duz, dot, inv_r2e, mj, vj, rhoj
    real(wp) :: pterm, xsph, rsum, vf, lr, sx, sz, rinv, ddx, ddz, d2, fac, pw, inr, vmv
    !$omp parallel do schedule(dynamic, 64) private(k, ui, wi, rhoi, prsi, sxxi, sxzi, szzi, mi, vi)
    do ii = 1, np
       ui = u(ii); wi = w(ii); rhoi = rho(ii); prsi = prs(ii)
       sxxi = sxx(ii); sxzi = sxz(ii); szzi = szz(ii); mi = mass(ii); vi = vol(ii)
       !$omp simd private(j, p, q, fix, fiz, dux, duz, dot, inv_r2e, mj, vj, rhoj, pterm, xsph, rsum, &
       !$omp& vf, lr, sx, sz, rinv, ddx, ddz, d2, fac, pw, inr, vmv)
       do k = hfirst(ii), hfirst(ii + 1) - 1
          j = hj(k); p = hpos(k); q = hmir(k)
          ddx = x(ii) - x(j); ddz = z(ii) - z(j)
          d2 = ddx * ddx + ddz * ddz
          call quad(d2, pw, fac, inr)
          fix = fac * ddx; fiz = fac * ddz
          dux = ui - u(j); duz = wi - w(j)
          rhoj = rho(j)
          rinv = 1.0_wp / ((d2 + eta2) * (rhoi + rhoj))
          inv_r2e = rinv * (rhoi + rhoj)
          rsum = rinv * (d2 + eta2)
          dot = ddx * dux + ddz * duz
          vmv = merge(dot * inv_r2e, -huge(1.0_wp), inr > 0.0_wp)
          mj = mass(j); vj = vol(j)
          vf = dux * fix + duz * fiz
          pterm = prsi + prs(j)
          lr = four_nu * rsum * (ddx * fix + ddz * fiz) * inv_r2e
          sx = (sxxi + sxx(j)) * fix + (sxzi + sxz(j)) * fiz
          sz = (sxzi + sxz(j)) * fix + (szzi + szz(j)) * fiz
          xsph = 2.0_wp * pw * rsum
          ! i's side (m_j, v_j), then j's (m_i, v_i; r, v and grad W change sign)
          rec(p, 1) = mj * (lr * dux + sx - pterm * fix)
          rec(p, 2) = mj * (lr * duz + sz - pterm * fiz)
          rec(p, 3) = mj * vf
          rec(p, 4) = 0.5_wp * mj * pterm * vf
          rec(p, 5) = -mj * dux * xsph
          rec(p, 6) = -mj * duz * xsph
          rec(p, 7) = vj * pw
          rec(p, 8) = -vj * dux * fix
          rec(p, 9) = -vj * dux * fiz
          rec(p, 10) = -vj * duz * fix
          rec(p, 11) = -vj * duz * fiz
          rec(p, 12) = vmv
          rec(q, 1) = -mi * (lr * dux + sx - pterm * fix)
          rec(q, 2) = -mi * (lr * duz + sz - pterm * fiz)
          rec(q, 3) = mi * vf
          rec(q, 4) = 0.5_wp * mi * pterm * vf
          rec(q, 5) = mi * dux * xsph
          rec(q, 6) = mi * duz * xsph
          rec(q, 7) = vi * pw
          rec(q, 8) = -vi * dux * fix
          rec(q, 9) = -vi * dux * fiz
          rec(q, 10) = -vi * duz * fix
          rec(q, 11) = -vi * duz * fiz
          rec(q, 12) = vmv
       end do
    end do
    !$omp end parallel do
  end subroutine pair_pass

  !> Pass 2: each particle's records in its list order.
  subroutine gather_pass(s)
    real(wp), intent(out) :: s(nv, np)
    integer :: ii, k
    real(wp) :: ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz, vm
    !$omp parallel do schedule(dynamic, 64) private(k, ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz, vm)
    do ii = 1, np
       ax = 0; az = 0; ar = 0; ate = 0; uxs = 0; wxs = 0; wsum = 0; gxx = 0; gxz = 0; gzx = 0; gzz = 0
       vm = -huge(1.0_wp)
       !$omp simd reduction(+:ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz) reduction(max:vm)
       do k = first(ii), first(ii + 1) - 1
          ax = ax + rec(k, 1); az = az + rec(k, 2); ar = ar + rec(k, 3); ate = ate + rec(k, 4)
          uxs = uxs + rec(k, 5); wxs = wxs + rec(k, 6); wsum = wsum + rec(k, 7)
          gxx = gxx + rec(k, 8); gxz = gxz + rec(k, 9); gzx = gzx + rec(k, 10); gzz = gzz + rec(k, 11)
          vm = max(vm, rec(k, 12))
       end do
       s(:, ii) = [ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz, vm]
    end do
    !$omp end parallel do
  end subroutine gather_pass

  !> Pass 1 of half2: both records at the pair's position (contiguous stores only).
  subroutine pair_pass2()
    integer(jk) :: j
    integer :: ii, k
    real(wp) :: ui, wi, rhoi, prsi, sxxi, sxzi, szzi, mi, vi, fix, fiz, dux, duz, dot, inv_r2e, mj, vj, rhoj
    real(wp) :: pterm, xsph, rsum, vf, lr, sx, sz, rinv, ddx, ddz, d2, fac, pw, inr, vmv
    !$omp parallel do schedule(dynamic, 64) private(k, ui, wi, rhoi, prsi, sxxi, sxzi, szzi, mi, vi)
    do ii = 1, np
       ui = u(ii); wi = w(ii); rhoi = rho(ii); prsi = prs(ii)
       sxxi = sxx(ii); sxzi = sxz(ii); szzi = szz(ii); mi = mass(ii); vi = vol(ii)
       !$omp simd private(j, fix, fiz, dux, duz, dot, inv_r2e, mj, vj, rhoj, pterm, xsph, rsum, &
       !$omp& vf, lr, sx, sz, rinv, ddx, ddz, d2, fac, pw, inr, vmv)
       do k = hfirst(ii), hfirst(ii + 1) - 1
          j = hj(k)
          ddx = x(ii) - x(j); ddz = z(ii) - z(j)
          d2 = ddx * ddx + ddz * ddz
          call quad(d2, pw, fac, inr)
          fix = fac * ddx; fiz = fac * ddz
          dux = ui - u(j); duz = wi - w(j)
          rhoj = rho(j)
          rinv = 1.0_wp / ((d2 + eta2) * (rhoi + rhoj))
          inv_r2e = rinv * (rhoi + rhoj)
          rsum = rinv * (d2 + eta2)
          dot = ddx * dux + ddz * duz
          vmv = merge(dot * inv_r2e, -huge(1.0_wp), inr > 0.0_wp)
          mj = mass(j); vj = vol(j)
          vf = dux * fix + duz * fiz
          pterm = prsi + prs(j)
          lr = four_nu * rsum * (ddx * fix + ddz * fiz) * inv_r2e
          sx = (sxxi + sxx(j)) * fix + (sxzi + sxz(j)) * fiz
          sz = (sxzi + sxz(j)) * fix + (szzi + szz(j)) * fiz
          xsph = 2.0_wp * pw * rsum
          reci(k, 1) = mj * (lr * dux + sx - pterm * fix)
          reci(k, 2) = mj * (lr * duz + sz - pterm * fiz)
          reci(k, 3) = mj * vf
          reci(k, 4) = 0.5_wp * mj * pterm * vf
          reci(k, 5) = -mj * dux * xsph
          reci(k, 6) = -mj * duz * xsph
          reci(k, 7) = vj * pw
          reci(k, 8) = -vj * dux * fix
          reci(k, 9) = -vj * dux * fiz
          reci(k, 10) = -vj * duz * fix
          reci(k, 11) = -vj * duz * fiz
          reci(k, 12) = vmv
          recj(k, 1) = -mi * (lr * dux + sx - pterm * fix)
          recj(k, 2) = -mi * (lr * duz + sz - pterm * fiz)
          recj(k, 3) = mi * vf
          recj(k, 4) = 0.5_wp * mi * pterm * vf
          recj(k, 5) = mi * dux * xsph
          recj(k, 6) = mi * duz * xsph
          recj(k, 7) = vi * pw
          recj(k, 8) = -vi * dux * fix
          recj(k, 9) = -vi * dux * fiz
          recj(k, 10) = -vi * duz * fix
          recj(k, 11) = -vi * duz * fiz
          recj(k, 12) = vmv
       end do
    end do
    !$omp end parallel do
  end subroutine pair_pass2

  !> Pass 2 of half2: the backward records through `back` (gathers), then the forward ones.
  subroutine gather_pass2(s)
    real(wp), intent(out) :: s(nv, np)
    integer :: ii, k
    integer(jk) :: b
    real(wp) :: ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz, vm
    !$omp parallel do schedule(dynamic, 64) private(k, ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz, vm)
    do ii = 1, np
       ax = 0; az = 0; ar = 0; ate = 0; uxs = 0; wxs = 0; wsum = 0; gxx = 0; gxz = 0; gzx = 0; gzz = 0
       vm = -huge(1.0_wp)
       !$omp simd private(b) reduction(+:ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz) reduction(max:vm)
       do k = first(ii), first(ii) + nbk(ii) - 1
          b = back(k)
          ax = ax + recj(b, 1); az = az + recj(b, 2); ar = ar + recj(b, 3); ate = ate + recj(b, 4)
          uxs = uxs + recj(b, 5); wxs = wxs + recj(b, 6); wsum = wsum + recj(b, 7)
          gxx = gxx + recj(b, 8); gxz = gxz + recj(b, 9); gzx = gzx + recj(b, 10); gzz = gzz + recj(b, 11)
          vm = max(vm, recj(b, 12))
       end do
       !$omp simd reduction(+:ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz) reduction(max:vm)
       do k = hfirst(ii), hfirst(ii + 1) - 1
          ax = ax + reci(k, 1); az = az + reci(k, 2); ar = ar + reci(k, 3); ate = ate + reci(k, 4)
          uxs = uxs + reci(k, 5); wxs = wxs + reci(k, 6); wsum = wsum + reci(k, 7)
          gxx = gxx + reci(k, 8); gxz = gxz + reci(k, 9); gzx = gzx + reci(k, 10); gzz = gzz + reci(k, 11)
          vm = max(vm, reci(k, 12))
       end do
       s(:, ii) = [ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz, vm]
    end do
    !$omp end parallel do
  end subroutine gather_pass2
  !> Slots in cell order (cells of side rc, column by column), as sphdrive keeps them.
  subroutine cell_order()
    integer :: l, s, ncz, key(np), cnt(0:np)
    integer, allocatable :: ord(:)
    ncz = int(maxval(z) / rc) + 1
    do l = 1, np
       key(l) = int(x(l) / rc) * ncz + int(z(l) / rc)
    end do
    allocate (lat(np), slot(np), ord(np))
    ! stable counting sort by key
    cnt = 0
    do l = 1, np
       cnt(min(key(l) + 1, np)) = cnt(min(key(l) + 1, np)) + 1
    end do
    do l = 1, np
       cnt(l) = cnt(l) + cnt(l - 1)
    end do
    do l = 1, np
       s = cnt(min(key(l), np - 1)) + 1
       cnt(min(key(l), np - 1)) = s
       ord(s) = l
    end do
    lat = ord
    do s = 1, np
       slot(lat(s)) = s
    end do
    x = x(lat); z = z(lat); u = u(lat); w = w(lat); rho = rho(lat); mass = mass(lat); vol = vol(lat)
    prs = prs(lat); sxx = sxx(lat); sxz = sxz(lat); szz = szz(lat)
  end subroutine cell_order

  !> The blocked lists (blocks of bsize consecutive slots): external entries (full
  !> style, padded to 4), the internal pairs once (forward, padded to 4), and each
  !> particle's internal backward entries as positions of its pairs' records.
  subroutine build_blocked()
    integer :: ii, k, ne, nf, nb, p, q
    integer(jk) :: jj
    integer, allocatable :: cnt(:)
    nblk = (np + bsize - 1) / bsize
    allocate (efirst(np + 1), ifirst(np + 1), bfirst(np + 1), cnt(np))
    efirst(1) = 1; ifirst(1) = 1; bfirst(1) = 1
    do ii = 1, np
       ne = 0; nf = 0; nb = 0
       do k = first(ii), first(ii + 1) - 1
          jj = lj(k)
          if (jj == ii) cycle
          if ((jj - 1) / bsize /= (ii - 1) / bsize) then
             ne = ne + 1
          else if (jj > ii) then
             nf = nf + 1
          else
             nb = nb + 1
          end if
       end do
       efirst(ii + 1) = efirst(ii) + ((ne + 3) / 4) * 4
       ifirst(ii + 1) = ifirst(ii) + ((nf + 3) / 4) * 4
       bfirst(ii + 1) = bfirst(ii) + nb
    end do
    allocate (ej(efirst(np + 1) - 1), ij(ifirst(np + 1) - 1), iback(bfirst(np + 1) - 1))
    allocate (bri(ifirst(np + 1) - 1, nv), brj(ifirst(np + 1) - 1, nv))
    cnt = 0
    do ii = 1, np
       p = efirst(ii); q = ifirst(ii)
       do k = first(ii), first(ii + 1) - 1
          jj = lj(k)
          if (jj == ii) cycle
          if ((jj - 1) / bsize /= (ii - 1) / bsize) then
             ej(p) = jj; p = p + 1
          else if (jj > ii) then
             ij(q) = jj
             cnt(jj) = cnt(jj) + 1
             iback(bfirst(jj) + cnt(jj) - 1) = q
             q = q + 1
          end if
       end do
       ej(p:efirst(ii + 1) - 1) = ii
       ij(q:ifirst(ii + 1) - 1) = ii
    end do
  end subroutine build_blocked

  !> The blocked variant: per block, its internal pairs once (records stay in cache),
  !> then each particle: external entries full style, backward records, forward records.
  subroutine blocked(s)
    real(wp), intent(out) :: s(nv, np)
    integer :: b, ii, k, k0, m
    integer(jk) :: j, bk
    real(wp) :: ui, wi, rhoi, prsi, sxxi, sxzi, szzi, mi, vi, fix, fiz, dux, duz, dot, inv_r2e, mj, vj, rhoj
    real(wp) :: pterm, xsph, rsum, vf, lr, sx, sz, rinv, ddx, ddz, d2, fac, pw, inr, vmv, cf, lam
    real(wp) :: ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz, vm
    integer, parameter :: chunk = 64
    integer(jk) :: jn(chunk)
    real(wp) :: drx(chunk), drz(chunk), rr2(chunk), cw(chunk), frx(chunk), frz(chunk), cin(chunk)
    !$omp parallel do schedule(dynamic, 1) private(ii, k, k0, m, jn, drx, drz, rr2, cw, frx, frz, cin, &
    !$omp& ui, wi, rhoi, prsi, sxxi, sxzi, szzi, mi, vi, ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz, vm)
    do b = 1, nblk
       do ii = (b - 1) * bsize + 1, min(b * bsize, np)
          ui = u(ii); wi = w(ii); rhoi = rho(ii); prsi = prs(ii)
          sxxi = sxx(ii); sxzi = sxz(ii); szzi = szz(ii); mi = mass(ii); vi = vol(ii)
          !$omp simd private(j, fix, fiz, dux, duz, dot, inv_r2e, mj, vj, rhoj, pterm, xsph, rsum, &
          !$omp& vf, lr, sx, sz, rinv, ddx, ddz, d2, fac, pw, inr, vmv)
          do k = ifirst(ii), ifirst(ii + 1) - 1
             j = ij(k)
             ddx = x(ii) - x(j); ddz = z(ii) - z(j)
             d2 = ddx * ddx + ddz * ddz
             call quad(d2, pw, fac, inr)
             fix = fac * ddx; fiz = fac * ddz
             dux = ui - u(j); duz = wi - w(j)
             rhoj = rho(j)
             rinv = 1.0_wp / ((d2 + eta2) * (rhoi + rhoj))
             inv_r2e = rinv * (rhoi + rhoj)
             rsum = rinv * (d2 + eta2)
             dot = ddx * dux + ddz * duz
             vmv = merge(dot * inv_r2e, -huge(1.0_wp), inr > 0.0_wp)
             mj = mass(j); vj = vol(j)
             vf = dux * fix + duz * fiz
             pterm = prsi + prs(j)
             lr = four_nu * rsum * (ddx * fix + ddz * fiz) * inv_r2e
             sx = (sxxi + sxx(j)) * fix + (sxzi + sxz(j)) * fiz
             sz = (sxzi + sxz(j)) * fix + (szzi + szz(j)) * fiz
             xsph = 2.0_wp * pw * rsum
             bri(k, 1) = mj * (lr * dux + sx - pterm * fix)
             bri(k, 2) = mj * (lr * duz + sz - pterm * fiz)
             bri(k, 3) = mj * vf
             bri(k, 4) = 0.5_wp * mj * pterm * vf
             bri(k, 5) = -mj * dux * xsph
             bri(k, 6) = -mj * duz * xsph
             bri(k, 7) = vj * pw
             bri(k, 8) = -vj * dux * fix
             bri(k, 9) = -vj * dux * fiz
             bri(k, 10) = -vj * duz * fix
             bri(k, 11) = -vj * duz * fiz
             bri(k, 12) = vmv
             brj(k, 1) = -mi * (lr * dux + sx - pterm * fix)
             brj(k, 2) = -mi * (lr * duz + sz - pterm * fiz)
             brj(k, 3) = mi * vf
             brj(k, 4) = 0.5_wp * mi * pterm * vf
             brj(k, 5) = mi * dux * xsph
             brj(k, 6) = mi * duz * xsph
             brj(k, 7) = vi * pw
             brj(k, 8) = -vi * dux * fix
             brj(k, 9) = -vi * dux * fiz
             brj(k, 10) = -vi * duz * fix
             brj(k, 11) = -vi * duz * fiz
             brj(k, 12) = vmv
          end do
       end do
       do ii = (b - 1) * bsize + 1, min(b * bsize, np)
          ui = u(ii); wi = w(ii); rhoi = rho(ii); prsi = prs(ii)
          sxxi = sxx(ii); sxzi = sxz(ii); szzi = szz(ii)
          ax = 0; az = 0; ar = 0; ate = 0; uxs = 0; wxs = 0; wsum = 0; gxx = 0; gxz = 0; gzx = 0; gzz = 0
          vm = -huge(1.0_wp)
          k0 = efirst(ii); m = efirst(ii + 1) - k0
          jn(1:m) = ej(k0:k0 + m - 1)
          !$omp simd private(j, ddx, ddz, d2, fac)
          do k = 1, m
             j = jn(k)
             ddx = x(ii) - x(j); ddz = z(ii) - z(j)
             d2 = ddx * ddx + ddz * ddz
             call quad(d2, cw(k), fac, cin(k))
             drx(k) = ddx; drz(k) = ddz; rr2(k) = d2
             frx(k) = fac * ddx; frz(k) = fac * ddz
          end do
          !$omp simd private(j, fix, fiz, dux, duz, dot, inv_r2e, mj, vj, rhoj, pterm, cf, xsph, rsum, &
          !$omp& vf, lam, sx, sz, rinv) reduction(+:ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz) &
          !$omp& reduction(max:vm)
          do k = 1, m
             j = jn(k)
             fix = frx(k); fiz = frz(k)
             dux = ui - u(j); duz = wi - w(j)
             rhoj = rho(j)
             rinv = 1.0_wp / ((rr2(k) + eta2) * (rhoi + rhoj))
             inv_r2e = rinv * (rhoi + rhoj)
             rsum = rinv * (rr2(k) + eta2)
             dot = drx(k) * dux + drz(k) * duz
             vm = max(vm, merge(dot * inv_r2e, -huge(1.0_wp), cin(k) > 0.0_wp))
             mj = mass(j); vj = vol(j)
             vf = dux * fix + duz * fiz
             ar = ar + mj * vf
             pterm = prsi + prs(j)
             cf = mj * pterm
             ax = ax - cf * fix
             az = az - cf * fiz
             ate = ate + 0.5_wp * mj * pterm * vf
             lam = mj * four_nu * rsum * (drx(k) * fix + drz(k) * fiz) * inv_r2e
             ax = ax + lam * dux
             az = az + lam * duz
             sx = (sxxi + sxx(j)) * fix + (sxzi + sxz(j)) * fiz
             sz = (sxzi + sxz(j)) * fix + (szzi + szz(j)) * fiz
             ax = ax + mj * sx
             az = az + mj * sz
             xsph = 2.0_wp * cw(k) * rsum
             uxs = uxs - mj * dux * xsph
             wxs = wxs - mj * duz * xsph
             wsum = wsum + vj * cw(k)
             gxx = gxx - vj * dux * fix
             gxz = gxz - vj * dux * fiz
             gzx = gzx - vj * duz * fix
             gzz = gzz - vj * duz * fiz
          end do
          !$omp simd private(bk) reduction(+:ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz) reduction(max:vm)
          do k = bfirst(ii), bfirst(ii + 1) - 1
             bk = iback(k)
             ax = ax + brj(bk, 1); az = az + brj(bk, 2); ar = ar + brj(bk, 3); ate = ate + brj(bk, 4)
             uxs = uxs + brj(bk, 5); wxs = wxs + brj(bk, 6); wsum = wsum + brj(bk, 7)
             gxx = gxx + brj(bk, 8); gxz = gxz + brj(bk, 9); gzx = gzx + brj(bk, 10); gzz = gzz + brj(bk, 11)
             vm = max(vm, brj(bk, 12))
          end do
          !$omp simd reduction(+:ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz) reduction(max:vm)
          do k = ifirst(ii), ifirst(ii + 1) - 1
             ax = ax + bri(k, 1); az = az + bri(k, 2); ar = ar + bri(k, 3); ate = ate + bri(k, 4)
             uxs = uxs + bri(k, 5); wxs = wxs + bri(k, 6); wsum = wsum + bri(k, 7)
             gxx = gxx + bri(k, 8); gxz = gxz + bri(k, 9); gzx = gzx + bri(k, 10); gzz = gzz + bri(k, 11)
             vm = max(vm, bri(k, 12))
          end do
          s(:, ii) = [ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz, vm]
       end do
    end do
    !$omp end parallel do
  end subroutine blocked
  !> full, fused: the kernel and the pair terms in one loop, no chunk arrays; with
  !> `one_div`, one division gives both 1/r (the quadratic kernel) and
  !> 1/((r^2 + eta^2)(rho_i + rho_j)) (the pair terms).
  subroutine full_fused(s, one_div)
    real(wp), intent(out) :: s(nv, np)
    logical, intent(in) :: one_div
    integer :: ii, k
    integer(jk) :: j
    real(wp) :: ui, wi, rhoi, prsi, sxxi, sxzi, szzi, fix, fiz, dux, duz, dot, inv_r2e, mj, vj, rhoj
    real(wp) :: pterm, cf, xsph, rsum, vf, lam, sx, sz, rinv, ddx, ddz, d2, fac, pw, inr, r, q, rm, dd, e2, rs
    real(wp) :: ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz, vm
    !$omp parallel do schedule(dynamic, 64) private(k, ui, wi, rhoi, prsi, sxxi, sxzi, szzi, &
    !$omp& ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz, vm)
    do ii = 1, np
       ui = u(ii); wi = w(ii); rhoi = rho(ii); prsi = prs(ii)
       sxxi = sxx(ii); sxzi = sxz(ii); szzi = szz(ii)
       ax = 0; az = 0; ar = 0; ate = 0; uxs = 0; wxs = 0; wsum = 0; gxx = 0; gxz = 0; gzx = 0; gzz = 0
       vm = -huge(1.0_wp)
       if (one_div) then
          !$omp simd private(j, fix, fiz, dux, duz, dot, inv_r2e, mj, vj, rhoj, pterm, cf, xsph, rsum, &
          !$omp& vf, lam, sx, sz, rinv, ddx, ddz, d2, fac, pw, inr, r, q, rm, dd, e2, rs) &
          !$omp& reduction(+:ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz) reduction(max:vm)
          do k = first(ii), first(ii + 1) - 1
             j = lj(k)
             ddx = x(ii) - x(j); ddz = z(ii) - z(j)
             d2 = ddx * ddx + ddz * ddz
             r = sqrt(d2)
             inr = merge(1.0_wp, 0.0_wp, r * ih < 2.0_wp .and. d2 < four_h2 .and. d2 >= 1.0e-18_wp)
             q = min(r * ih, 2.0_wp)
             pw = a * (0.25_wp * q * q - q + 1.0_wp) * inr
             rhoj = rho(j)
             rm = max(r, 1.0e-9_wp); e2 = d2 + eta2; rs = rhoi + rhoj
             dd = 1.0_wp / (rm * e2 * rs)
             fac = a * ih * (0.5_wp * ih - dd * e2 * rs) * inr
             rinv = dd * rm
             fix = fac * ddx; fiz = fac * ddz
             dux = ui - u(j); duz = wi - w(j)
             inv_r2e = rinv * rs
             rsum = rinv * e2
             dot = ddx * dux + ddz * duz
             vm = max(vm, merge(dot * inv_r2e, -huge(1.0_wp), inr > 0.0_wp))
             mj = mass(j); vj = vol(j)
             vf = dux * fix + duz * fiz
             ar = ar + mj * vf
             pterm = prsi + prs(j)
             cf = mj * pterm
             ax = ax - cf * fix
             az = az - cf * fiz
             ate = ate + 0.5_wp * mj * pterm * vf
             lam = mj * four_nu * rsum * (ddx * fix + ddz * fiz) * inv_r2e
             ax = ax + lam * dux
             az = az + lam * duz
             sx = (sxxi + sxx(j)) * fix + (sxzi + sxz(j)) * fiz
             sz = (sxzi + sxz(j)) * fix + (szzi + szz(j)) * fiz
             ax = ax + mj * sx
             az = az + mj * sz
             xsph = 2.0_wp * pw * rsum
             uxs = uxs - mj * dux * xsph
             wxs = wxs - mj * duz * xsph
             wsum = wsum + vj * pw
             gxx = gxx - vj * dux * fix
             gxz = gxz - vj * dux * fiz
             gzx = gzx - vj * duz * fix
             gzz = gzz - vj * duz * fiz
          end do
       else
          !$omp simd private(j, fix, fiz, dux, duz, dot, inv_r2e, mj, vj, rhoj, pterm, cf, xsph, rsum, &
          !$omp& vf, lam, sx, sz, rinv, ddx, ddz, d2, fac, pw, inr) &
          !$omp& reduction(+:ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz) reduction(max:vm)
          do k = first(ii), first(ii + 1) - 1
             j = lj(k)
             ddx = x(ii) - x(j); ddz = z(ii) - z(j)
             d2 = ddx * ddx + ddz * ddz
             call quad(d2, pw, fac, inr)
             fix = fac * ddx; fiz = fac * ddz
             dux = ui - u(j); duz = wi - w(j)
             rhoj = rho(j)
             rinv = 1.0_wp / ((d2 + eta2) * (rhoi + rhoj))
             inv_r2e = rinv * (rhoi + rhoj)
             rsum = rinv * (d2 + eta2)
             dot = ddx * dux + ddz * duz
             vm = max(vm, merge(dot * inv_r2e, -huge(1.0_wp), inr > 0.0_wp))
             mj = mass(j); vj = vol(j)
             vf = dux * fix + duz * fiz
             ar = ar + mj * vf
             pterm = prsi + prs(j)
             cf = mj * pterm
             ax = ax - cf * fix
             az = az - cf * fiz
             ate = ate + 0.5_wp * mj * pterm * vf
             lam = mj * four_nu * rsum * (ddx * fix + ddz * fiz) * inv_r2e
             ax = ax + lam * dux
             az = az + lam * duz
             sx = (sxxi + sxx(j)) * fix + (sxzi + sxz(j)) * fiz
             sz = (sxzi + sxz(j)) * fix + (szzi + szz(j)) * fiz
             ax = ax + mj * sx
             az = az + mj * sz
             xsph = 2.0_wp * pw * rsum
             uxs = uxs - mj * dux * xsph
             wxs = wxs - mj * duz * xsph
             wsum = wsum + vj * pw
             gxx = gxx - vj * dux * fix
             gxz = gxz - vj * dux * fiz
             gzx = gzx - vj * duz * fix
             gzz = gzz - vj * duz * fiz
          end do
       end if
       s(:, ii) = [ax, az, ar, ate, uxs, wxs, wsum, gxx, gxz, gzx, gzz, vm]
    end do
    !$omp end parallel do
  end subroutine full_fused
end program half_list

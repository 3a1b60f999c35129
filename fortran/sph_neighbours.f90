!> The neighbour layer: one list, one traversal, used by every pair sum.
!>
!> A full (both directions) Verlet list of radius rc = (1 + skin) 2h in CSR
!> form, built from the cell grid of sph_divide and kept until some particle
!> has moved more than half the skin (then no pair inside 2h can be missing).
!> Each particle i gathers over its own list only: its sums stay in registers,
!> nothing is written to a neighbour, so threads need no colouring and the
!> result does not depend on the thread count.
!>
!> The entries of particle i are first(i) .. first(i+1)-1: its fluid
!> neighbours first (nfl(i) of them), then its boundary neighbours. Which pairs
!> are listed (`list_interaction`): a fluid particle lists every particle, a
!> boundary particle only fluid ones and only under dynamic boundaries
!> (boundary-boundary pairs are never computed, docs/spec/numerics.md §neighbours),
!> except a floating-body particle, which lists every particle (docs/spec/bodies.md §bodies).
!> `list_all` lists every pair (neighbour search tests).
!>
!> `load_chunk` turns up to `chunk` list entries of one particle into pair
!> data (r_ij, W, grad_i W) with one kernel loop: the consumers (rates,
!> filters, KGC, velocity gradients) are plain loops over that chunk. The
!> fluid rates of the SPHysics scheme compute the same pair data inside their
!> pair loops instead (sph_ac_fused, with `min_image` and the kernels'
!> `<kernel>_pair`), over the same list and chunks.
module sph_neighbours
  use sph_kinds, only: wp
  use, intrinsic :: iso_fortran_env, only: int64
  use sph_types, only: sph_state, kind_fluid, kind_floating
  use sph_kernel, only: kernel_params, kernel_gaussian, kernel_quadratic, kernel_cubic, kernel_wendland, &
       wendland_pair, quadratic_pair, cubic_pair, gaussian_pair
  use sph_divide, only: cell_grid, cell_column, ensure_int, ensure_real
  implicit none
  private

  integer, parameter, public :: chunk = 64           !< pair entries per load_chunk
  !> Kind of the neighbour slots of a chunk (jn): 64-bit like the doubles of the pair data,
  !> so that the vectorised pair loops run 4 entries per AVX2 vector (a 32-bit index makes
  !> gfortran process 8 entries per iteration, in twice the registers: measured, many spills).
  integer, parameter, public :: jk = int64
  integer, parameter, public :: list_interaction = 1
  integer, parameter, public :: list_all = 2
  !> Under list_interaction, the fluid and the boundary section of every particle are
  !> padded to a multiple of list_pad entries with the particle itself (r = 0: inr = 0,
  !> W = grad W = 0, so a padded entry adds exact zeros to every sum): the vectorised
  !> pair loops (4 doubles per AVX2 vector) then never run their scalar remainder.
  integer, parameter, public :: list_pad = 4

  type, public :: neighbour_list
     logical :: valid = .false.
     integer :: n = 0                 !< particles (slots) covered
     integer :: mode = list_interaction
     logical :: dbc = .false.         !< boundary particles list their fluid neighbours
     real(wp) :: rc = 0.0_wp          !< list radius [m]
     real(wp) :: half_skin2 = 0.0_wp  !< (skin/2)^2: rebuild when a particle moved farther [m2]
     real(wp) :: lx = 0.0_wp          !< period (0: not periodic) [m]
     real(wp) :: half_lx = huge(1.0_wp) !< period/2, huge when not periodic
     integer :: builds = 0            !< list builds so far (diagnostics)
     integer, allocatable :: first(:) !< size n+1
     integer, allocatable :: nfl(:)   !< fluid neighbours of each particle
     integer, allocatable :: j(:)     !< neighbour slots
     real(wp), allocatable :: xref(:), zref(:)  !< positions at the build
  end type neighbour_list

  !> The pair data of up to `chunk` neighbours j of one particle i live in
  !> plain local arrays of the consumer (a derived-type buffer defeats gfortran's
  !> vectoriser once inlined): jn (slots), r_ij = r_i - r_j (minimum image) as
  !> drx, drz, rr2; W_ij as w; grad_i W_ij = (frx, frz); inr = 1 inside the
  !> support, 0 for skin entries (whose W and gradient are 0).

  public :: build_list, list_is_stale, load_chunk, min_image

contains

  !> Minimum-image x separation on a period lx (SPHysics' periodic celij):
  !> dx - lx if dx > lx/2, dx + lx if dx < -lx/2. Branch-free, and the exact
  !> identity when not periodic (lx = 0, half_lx = huge).
  elemental real(wp) function min_image(dx, lx, half_lx) result(d)
    real(wp), intent(in) :: dx, lx, half_lx
    d = dx - merge(lx, 0.0_wp, dx > half_lx) + merge(lx, 0.0_wp, dx < -half_lx)
  end function min_image

  !> True when the list must be rebuilt: never built, or some particle has
  !> moved more than half the skin since (boundaries and inactive particles included).
  logical function list_is_stale(nl, st) result(stale)
    type(neighbour_list), intent(in) :: nl
    type(sph_state), intent(in) :: st
    integer :: s
    real(wp) :: d2max, ddx, ddz
    stale = .true.
    if (.not. nl%valid .or. nl%n /= st%np) return
    d2max = 0.0_wp
    !$omp parallel do schedule(static) private(ddx, ddz) reduction(max:d2max)
    do s = 1, st%np
       ddx = min_image(st%x(s) - nl%xref(s), nl%lx, nl%half_lx)
       ddz = st%z(s) - nl%zref(s)
       d2max = max(d2max, ddx * ddx + ddz * ddz)
    end do
    !$omp end parallel do
    stale = .not. (d2max <= nl%half_skin2)
  end function list_is_stale

  !> Build the list of radius rc from the binning `cg` (cell side >= rc) of the
  !> active particles. `skin` is the part of rc beyond the support [m].
  subroutine build_list(nl, cg, st, mode, dbc, rc, skin)
    type(neighbour_list), intent(inout) :: nl
    type(cell_grid), intent(in) :: cg
    type(sph_state), intent(in) :: st
    integer, intent(in) :: mode
    logical, intent(in) :: dbc
    real(wp), intent(in) :: rc, skin
    integer :: i, np, total, nf, nbd, pad

    np = st%np
    nl%n = np
    nl%mode = mode
    nl%dbc = dbc
    nl%rc = rc
    nl%half_skin2 = (0.5_wp * skin)**2
    nl%lx = cg%lx
    nl%half_lx = huge(1.0_wp)
    if (cg%periodic) nl%half_lx = 0.5_wp * cg%lx
    call ensure_int(nl%first, np + 1)
    call ensure_int(nl%nfl, np)
    call ensure_real(nl%xref, np)
    call ensure_real(nl%zref, np)
    pad = 1
    if (mode == list_interaction) pad = list_pad

    ! Pass 1: counts (first(i+1) holds the count of i), pass 2: fill.
    !$omp parallel do schedule(dynamic, 256) private(nf, nbd)
    do i = 1, np
       call scan(i, .false., nf, nbd)
       nf = padded(nf); nbd = padded(nbd)
       nl%nfl(i) = nf
       nl%first(i + 1) = nf + nbd
    end do
    !$omp end parallel do
    nl%first(1) = 1
    do i = 1, np
       nl%first(i + 1) = nl%first(i + 1) + nl%first(i)
    end do
    total = nl%first(np + 1) - 1
    if (allocated(nl%j)) then
       if (size(nl%j) < total) deallocate (nl%j)
    end if
    if (.not. allocated(nl%j)) allocate (nl%j(max(total + total / 8, 1)))
    !$omp parallel do schedule(dynamic, 256) private(nf, nbd)
    do i = 1, np
       call scan(i, .true., nf, nbd)
       nl%xref(i) = st%x(i)
       nl%zref(i) = st%z(i)
    end do
    !$omp end parallel do
    nl%valid = .true.
    nl%builds = nl%builds + 1

  contains

    !> n rounded up to a multiple of pad.
    pure integer function padded(n)
      integer, intent(in) :: n
      padded = ((n + pad - 1) / pad) * pad
    end function padded

    !> Count (fill = .false.) or store the neighbours of slot i: the columns
    !> kx-1..kx+1 of its cell, rows kz-1..kz+1 (consecutive cells).
    subroutine scan(i, fill, nf, nbd)
      integer, intent(in) :: i
      logical, intent(in) :: fill
      integer, intent(out) :: nf, nbd
      integer :: c, kx, kz, jx, jxx, k, jj, klo, khi, zlo, zhi, pf, pb
      real(wp) :: xi, zi, ddx, ddz, rc2
      logical :: ifluid, jfluid, ifloat
      nf = 0; nbd = 0; pf = 0; pb = 0
      c = cg%pcell(i)
      if (c == 0) return
      ifluid = (st%kind(i) == kind_fluid)
      ! A floating-body particle lists every neighbour, for both boundary treatments: its
      ! body's force sums all pair terms (docs/spec/bodies.md §bodies).
      ifloat = (st%kind(i) == kind_floating)
      if (mode == list_interaction .and. .not. ifluid .and. .not. dbc .and. .not. ifloat) return
      kx = (c - 1) / cg%ncz + 1
      kz = c - (kx - 1) * cg%ncz
      zlo = max(kz - 1, 1); zhi = min(kz + 1, cg%ncz)
      xi = st%x(i); zi = st%z(i)
      rc2 = rc * rc
      if (fill) then
         pf = nl%first(i)
         pb = nl%first(i) + nl%nfl(i)
      end if
      do jxx = kx - 1, kx + 1
         jx = cell_column(cg, jxx)
         if (jx < 1) cycle
         klo = cg%cell_start(zlo + (jx - 1) * cg%ncz)
         khi = cg%cell_start(zhi + 1 + (jx - 1) * cg%ncz) - 1
         do k = klo, khi
            jj = cg%order(k)
            if (jj == i) cycle
            jfluid = (st%kind(jj) == kind_fluid)
            ! Under DBC a wall particle also lists the floating-body particles: their
            ! pairs enter the continuity of both (the DBC contact of body and wall).
            if (mode == list_interaction .and. .not. ifluid .and. .not. jfluid .and. .not. ifloat &
                 .and. .not. (dbc .and. st%kind(jj) == kind_floating)) cycle
            ddx = min_image(xi - st%x(jj), nl%lx, nl%half_lx)
            ddz = zi - st%z(jj)
            if (ddx * ddx + ddz * ddz >= rc2) cycle
            if (jfluid) then
               nf = nf + 1
               if (fill) then
                  nl%j(pf) = jj; pf = pf + 1
               end if
            else
               nbd = nbd + 1
               if (fill) then
                  nl%j(pb) = jj; pb = pb + 1
               end if
            end if
         end do
      end do
      if (fill) then
         ! the padding: entries of i itself up to the section ends
         nl%j(pf:nl%first(i) + nl%nfl(i) - 1) = i
         nl%j(pb:nl%first(i + 1) - 1) = i
      end if
    end subroutine scan
  end subroutine build_list

  !> Pair data of list entries k0 .. k0+m-1 (m <= chunk) of particle i: one
  !> loop per kernel (the choice is made once per call, not per pair).
  subroutine load_chunk(nl, kp, x, z, i, k0, m, jn, drx, drz, rr2, w, frx, frz, inr)
    type(neighbour_list), intent(in) :: nl
    type(kernel_params), intent(in) :: kp
    real(wp), intent(in) :: x(*), z(*)
    integer, intent(in) :: i, k0, m
    integer(jk), intent(out) :: jn(chunk)
    real(wp), intent(out) :: drx(chunk), drz(chunk), rr2(chunk), w(chunk), frx(chunk), frz(chunk), inr(chunk)
    integer :: k
    integer(jk) :: jj
    real(wp) :: xi, zi, ddx, ddz, d2, fac, a, ih, four_h2, lx, half_lx
    xi = x(i); zi = z(i)
    a = kp%a; ih = kp%inv_h; four_h2 = 4.0_wp * kp%h * kp%h
    lx = nl%lx; half_lx = nl%half_lx
    jn(1:m) = nl%j(k0:k0 + m - 1)
    select case (kp%kind)
    case (kernel_wendland)
       !$omp simd private(jj, ddx, ddz, d2, fac)
       do k = 1, m
          jj = jn(k)
          ddx = min_image(xi - x(jj), lx, half_lx)
          ddz = zi - z(jj)
          d2 = ddx * ddx + ddz * ddz
          call wendland_pair(d2, a, ih, four_h2, w(k), fac, inr(k))
          drx(k) = ddx; drz(k) = ddz; rr2(k) = d2
          frx(k) = fac * ddx; frz(k) = fac * ddz
       end do
    case (kernel_quadratic)
       !$omp simd private(jj, ddx, ddz, d2, fac)
       do k = 1, m
          jj = jn(k)
          ddx = min_image(xi - x(jj), lx, half_lx)
          ddz = zi - z(jj)
          d2 = ddx * ddx + ddz * ddz
          call quadratic_pair(d2, a, ih, four_h2, w(k), fac, inr(k))
          drx(k) = ddx; drz(k) = ddz; rr2(k) = d2
          frx(k) = fac * ddx; frz(k) = fac * ddz
       end do
    case (kernel_cubic)
       !$omp simd private(jj, ddx, ddz, d2, fac)
       do k = 1, m
          jj = jn(k)
          ddx = min_image(xi - x(jj), lx, half_lx)
          ddz = zi - z(jj)
          d2 = ddx * ddx + ddz * ddz
          call cubic_pair(d2, a, ih, four_h2, w(k), fac, inr(k))
          drx(k) = ddx; drz(k) = ddz; rr2(k) = d2
          frx(k) = fac * ddx; frz(k) = fac * ddz
       end do
    case default
       !$omp simd private(jj, ddx, ddz, d2, fac)
       do k = 1, m
          jj = jn(k)
          ddx = min_image(xi - x(jj), lx, half_lx)
          ddz = zi - z(jj)
          d2 = ddx * ddx + ddz * ddz
          call gaussian_pair(d2, a, ih, four_h2, w(k), fac, inr(k))
          drx(k) = ddx; drz(k) = ddz; rr2(k) = d2
          frx(k) = fac * ddx; frz(k) = fac * ddz
       end do
    end select
  end subroutine load_chunk
end module sph_neighbours

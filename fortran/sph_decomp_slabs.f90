!> The slab layout of sph_decomp (docs/mpi.md): the decomposition's state
!> (`decomp_t`), the cuts along x and their rebalancing, and the record of a
!> particle's full state that migration and the gather to rank 0 carry; plus
!> the small helpers (displacements, allocation, timing, sorting) of the
!> communication routines in sph_decomp.
module sph_decomp_slabs
  use sph_kinds, only: wp
  use sph_types, only: sph_state
  use sph_divide, only: ensure_int
  use sph_comm, only: comm_t
  use, intrinsic :: iso_fortran_env, only: int64
  implicit none
  private

  integer, parameter, public :: nfull = 40   !< doubles of a particle's full state (migration, gather)
  !> Rebalance when the largest slab holds more than (1 + lb_threshold) times the mean.
  real(wp), parameter :: lb_threshold = 0.05_wp

  type, public :: decomp_t
     logical :: active = .false.
     type(comm_t) :: c
     integer :: nlost0 = 0                 !< nlost at attach, less the parked fluid then
     real(wp), allocatable :: cuts(:)      !< 0:size; rank r owns [cuts(r), cuts(r+1))
     integer, allocatable :: owner(:)      !< by id: the owning rank
     logical, allocatable :: ghost(:)      !< by id: a ghost on this rank
     integer, allocatable :: scount(:), sdisp(:), rcount(:), rdisp(:)  !< halo lists, 0:size-1
     integer, allocatable :: sslot(:), rslot(:)  !< halo slots (valid until the next rebuild)
     integer, allocatable :: gflag(:)      !< the ghosts' iflag while they are masked
     integer, allocatable :: cnt(:), cnt2(:), dsp(:), dsp2(:)          !< work, 0:size-1
     real(wp), allocatable :: sbuf(:), rbuf(:), gbuf(:)
     logical :: lists = .false.            !< halo lists built
     ! Statistics (this rank): bytes and messages sent, particles migrated here, ...
     real(wp) :: halo_bytes = 0.0_wp, halo_msgs = 0.0_wp, migrated = 0.0_wp
     real(wp) :: rebuilds = 0.0_wp, evaluations = 0.0_wp, comm_s = 0.0_wp, coll = 0.0_wp
     real(wp) :: rebalances = 0.0_wp
     ! ... and the collectives (reductions, all-gathers, broadcasts) and the bytes of their results here
     real(wp) :: coll_calls = 0.0_wp, coll_bytes = 0.0_wp
  end type decomp_t

  public :: full_array, pack_full, unpack_full, place_cuts, rebalance, slab_of
  public :: offsets, alloc_int, alloc_int0, tick, tock, collective, heapsort

contains

  !> Cuts at the quantiles of the active particles' x (equal counts, midway
  !> between neighbouring x); every rank computes the same from the same x.
  subroutine place_cuts(dc, st)
    type(decomp_t), intent(inout) :: dc
    type(sph_state), intent(in) :: st
    real(wp), allocatable :: xs(:)
    integer :: s, n, r, p
    p = dc%c%size
    n = count(st%iflag(1:st%np) /= 0)
    allocate (xs(max(n, 1)))
    n = 0
    do s = 1, st%np
       if (st%iflag(s) == 0) cycle
       n = n + 1
       xs(n) = st%x(s)
    end do
    call heapsort(xs(1:n))
    dc%cuts(0) = -huge(1.0_wp)
    dc%cuts(p) = huge(1.0_wp)
    do r = 1, p - 1
       s = max(1, min(n - 1, (r * n) / p))
       if (n >= 2) then
          dc%cuts(r) = 0.5_wp * (xs(s) + xs(s + 1))
       else
          dc%cuts(r) = huge(1.0_wp)
       end if
    end do
  end subroutine place_cuts

  !> Dynamic load balancing (work = active particles): at the start of a step,
  !> when the slabs by the current cuts would be imbalanced by more than
  !> lb_threshold, new cuts at the quantiles (migrate then moves the particles).
  !> Every rank decides the same from the gathered positions.
  subroutine rebalance(dc, st)
    type(decomp_t), intent(inout) :: dc
    type(sph_state), intent(in) :: st
    integer :: s, n(0:dc%c%size - 1)
    if (dc%c%size == 1) return
    n = 0
    do s = 1, st%np
       if (st%iflag(s) /= 0) n(slab_of(dc, st%x(s))) = n(slab_of(dc, st%x(s))) + 1
    end do
    if (real(maxval(n), wp) * real(dc%c%size, wp) <= (1.0_wp + lb_threshold) * real(sum(n), wp)) return
    call place_cuts(dc, st)
    dc%rebalances = dc%rebalances + 1.0_wp
  end subroutine rebalance

  integer function slab_of(dc, x) result(r)
    type(decomp_t), intent(in) :: dc
    real(wp), intent(in) :: x
    r = 0
    do while (r < dc%c%size - 1)
       if (x < dc%cuts(r + 1)) exit
       r = r + 1
    end do
  end function slab_of

  !> The real per-particle array with code m of the full state (1..nfull-1; nfull is iflag).
  function full_array(st, m) result(a)
    type(sph_state), intent(in), target :: st
    integer, intent(in) :: m
    real(wp), pointer :: a(:)
    select case (m)
    case (1); a => st%x
    case (2); a => st%z
    case (3); a => st%u
    case (4); a => st%w
    case (5); a => st%rho
    case (6); a => st%p
    case (7); a => st%mass
    case (8); a => st%cs
    case (9); a => st%te
    case (10); a => st%dudt
    case (11); a => st%dwdt
    case (12); a => st%drhodt
    case (13); a => st%dtedt
    case (14); a => st%xcor
    case (15); a => st%zcor
    case (16); a => st%xo
    case (17); a => st%zo
    case (18); a => st%uo
    case (19); a => st%wo
    case (20); a => st%rhoo
    case (21); a => st%teo
    case (22); a => st%dudt_m
    case (23); a => st%dwdt_m
    case (24); a => st%drhodt_m
    case (25); a => st%um
    case (26); a => st%wm
    case (27); a => st%rhom
    case (28); a => st%sps_xx
    case (29); a => st%sps_xz
    case (30); a => st%sps_zz
    case (31); a => st%dudx
    case (32); a => st%dudz
    case (33); a => st%dwdx
    case (34); a => st%dwdz
    case (35); a => st%vort
    case (36); a => st%l11
    case (37); a => st%l12
    case (38); a => st%l21
    case (39); a => st%l22
    case default; a => st%x
    end select
  end function full_array

  subroutine pack_full(st, s, buf)
    type(sph_state), intent(in), target :: st
    integer, intent(in) :: s
    real(wp), intent(out) :: buf(nfull)
    integer :: m
    real(wp), pointer :: a(:)
    do m = 1, nfull - 1
       a => full_array(st, m)
       buf(m) = a(s)
    end do
    buf(nfull) = real(st%iflag(s), wp)
  end subroutine pack_full

  subroutine unpack_full(st, s, buf)
    type(sph_state), intent(inout), target :: st
    integer, intent(in) :: s
    real(wp), intent(in) :: buf(nfull)
    integer :: m
    real(wp), pointer :: a(:)
    do m = 1, nfull - 1
       a => full_array(st, m)
       a(s) = buf(m)
    end do
    st%iflag(s) = nint(buf(nfull))
  end subroutine unpack_full

  subroutine offsets(counts, displs)
    integer, intent(in) :: counts(0:)
    integer, intent(out) :: displs(0:)
    integer :: r
    displs(0) = 0
    do r = 1, size(counts) - 1
       displs(r) = displs(r - 1) + counts(r - 1)
    end do
  end subroutine offsets

  subroutine alloc_int(a, n)
    integer, allocatable, intent(inout) :: a(:)
    integer, intent(in) :: n
    call ensure_int(a, n)
  end subroutine alloc_int

  subroutine alloc_int0(a, p)
    integer, allocatable, intent(inout) :: a(:)
    integer, intent(in) :: p
    if (allocated(a)) deallocate (a)
    allocate (a(0:p - 1), source=0)
  end subroutine alloc_int0

  subroutine tick(t0)
    integer(int64), intent(out) :: t0
    call system_clock(t0)
  end subroutine tick

  subroutine tock(dc, t0)
    type(decomp_t), intent(inout) :: dc
    integer(int64), intent(in) :: t0
    integer(int64) :: t1, rate
    call system_clock(t1, rate)
    dc%comm_s = dc%comm_s + real(t1 - t0, wp) / real(rate, wp)
    dc%coll = dc%coll + 1.0_wp
  end subroutine tock

  !> Count one collective whose result on this rank is `nbytes` bytes (statistics only).
  subroutine collective(dc, nbytes)
    type(decomp_t), intent(inout) :: dc
    real(wp), intent(in) :: nbytes
    if (dc%c%size == 1) return
    dc%coll_calls = dc%coll_calls + 1.0_wp
    dc%coll_bytes = dc%coll_bytes + nbytes
  end subroutine collective

  !> Sort a ascending (heapsort, in place).
  subroutine heapsort(a)
    real(wp), intent(inout) :: a(:)
    integer :: n, i, k
    real(wp) :: t
    n = size(a)
    do i = n / 2, 1, -1
       call sift(i, n)
    end do
    do k = n, 2, -1
       t = a(1); a(1) = a(k); a(k) = t
       call sift(1, k - 1)
    end do
  contains
    subroutine sift(lo, hi)
      integer, intent(in) :: lo, hi
      integer :: r, c
      real(wp) :: v
      r = lo
      v = a(r)
      do
         c = 2 * r
         if (c > hi) exit
         if (c < hi) then
            if (a(c + 1) > a(c)) c = c + 1
         end if
         if (a(c) <= v) exit
         a(r) = a(c)
         r = c
      end do
      a(r) = v
    end subroutine sift
  end subroutine heapsort
end module sph_decomp_slabs

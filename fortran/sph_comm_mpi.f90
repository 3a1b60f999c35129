!> The communication layer of the slab decomposition (sph_decomp) over MPI
!> (Fortran `mpi_f08`; meson option `mpi`; sph_comm re-exports it). Python owns MPI: mpi4py initialises
!> it and hands over a communicator as its Fortran handle (`comm.py2f()`), so
!> f90wrap only ever sees an integer (docs: docs/mpi.md). Every routine is
!> collective over the communicator except comm_library_version; all are
!> called outside OpenMP regions (MPI_THREAD_FUNNELED is enough for the kernel;
!> Python asks for MPI_THREAD_SERIALIZED because its kernel thread and main
!> thread take turns).
module sph_comm_mpi
  use sph_kinds, only: wp, err_ok, err_setup
  use mpi_f08, only: MPI_Comm, MPI_Request, MPI_Initialized, MPI_Comm_rank, MPI_Comm_size, &
       MPI_Allreduce, MPI_Allgather, MPI_Allgatherv, MPI_Isend, MPI_Irecv, MPI_Waitall, MPI_Bcast, &
       MPI_Get_library_version, MPI_INTEGER, MPI_DOUBLE_PRECISION, MPI_CHARACTER, MPI_SUM, MPI_MAX, &
       MPI_MIN, MPI_IN_PLACE, MPI_STATUSES_IGNORE, MPI_MAX_LIBRARY_VERSION_STRING, MPI_Op
  implicit none
  private

  !> A communicator: the Fortran handle, rank and size.
  type, public :: comm_t
     integer :: fcomm = 0
     integer :: rank = 0
     integer :: size = 1
  end type comm_t

  integer, parameter, public :: op_sum = 1, op_max = 2, op_min = 3
  logical, parameter, public :: comm_has_mpi = .true.
  integer, parameter :: tag_exchange = 7301

  public :: comm_attach, comm_allreduce_int, comm_allreduce_real, comm_allgather_real
  public :: comm_allgatherv_real, comm_exchange_real, comm_bcast_string, comm_library_version

contains

  pure function handle(c) result(comm)
    type(comm_t), intent(in) :: c
    type(MPI_Comm) :: comm
    comm%MPI_VAL = c%fcomm
  end function handle

  function reduction_op(op) result(o)
    integer, intent(in) :: op
    type(MPI_Op) :: o
    select case (op)
    case (op_max); o = MPI_MAX
    case (op_min); o = MPI_MIN
    case default; o = MPI_SUM
    end select
  end function reduction_op

  !> Attach to the communicator with Fortran handle `fcomm` (mpi4py: comm.py2f(); Open MPI's
  !> COMM_WORLD is 0); fcomm < 0: one rank without MPI calls.
  subroutine comm_attach(c, fcomm, ierr, errmsg)
    type(comm_t), intent(out) :: c
    integer, intent(in) :: fcomm
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    logical :: up
    ierr = err_ok
    c%fcomm = fcomm
    if (fcomm < 0) return            ! one rank, no MPI call
    call MPI_Initialized(up)
    if (.not. up) then
       ierr = err_setup
       errmsg = 'MPI is not initialised: import mpi4py.MPI before attaching a communicator'
       return
    end if
    call MPI_Comm_rank(handle(c), c%rank)
    call MPI_Comm_size(handle(c), c%size)
  end subroutine comm_attach

  subroutine comm_allreduce_int(c, a, op)
    type(comm_t), intent(in) :: c
    integer, intent(inout) :: a(:)
    integer, intent(in) :: op
    if (c%size == 1) return
    call MPI_Allreduce(MPI_IN_PLACE, a, size(a), MPI_INTEGER, reduction_op(op), handle(c))
  end subroutine comm_allreduce_int

  subroutine comm_allreduce_real(c, a, op)
    type(comm_t), intent(in) :: c
    real(wp), intent(inout) :: a(:)
    integer, intent(in) :: op
    if (c%size == 1) return
    call MPI_Allreduce(MPI_IN_PLACE, a, size(a), MPI_DOUBLE_PRECISION, reduction_op(op), handle(c))
  end subroutine comm_allreduce_real

  !> recv(1 + r n : (r + 1) n) = send of rank r, n = size(send).
  subroutine comm_allgather_real(c, send, recv)
    type(comm_t), intent(in) :: c
    real(wp), intent(in) :: send(:)
    real(wp), intent(out) :: recv(:)
    if (c%size == 1) then
       recv(1:size(send)) = send
       return
    end if
    call MPI_Allgather(send, size(send), MPI_DOUBLE_PRECISION, recv, size(send), MPI_DOUBLE_PRECISION, &
         handle(c))
  end subroutine comm_allgather_real

  !> Concatenation in rank order of send(1:counts(rank)) of every rank.
  subroutine comm_allgatherv_real(c, send, counts, recv)
    type(comm_t), intent(in) :: c
    real(wp), intent(in) :: send(:)
    integer, intent(in) :: counts(0:)
    real(wp), intent(out) :: recv(:)
    integer :: displs(0:c%size - 1), r
    if (c%size == 1) then
       recv(1:counts(0)) = send(1:counts(0))
       return
    end if
    displs(0) = 0
    do r = 1, c%size - 1
       displs(r) = displs(r - 1) + counts(r - 1)
    end do
    call MPI_Allgatherv(send, counts(c%rank), MPI_DOUBLE_PRECISION, recv, counts(0:c%size - 1), displs, &
         MPI_DOUBLE_PRECISION, handle(c))
  end subroutine comm_allgatherv_real

  !> Point-to-point exchange: send(sdisp(r)+1 : sdisp(r)+scount(r)) goes to rank r,
  !> recv(rdisp(r)+1 : ...) comes from rank r; the counts are known on both sides
  !> (no message for a zero count). Returns the messages sent.
  subroutine comm_exchange_real(c, send, scount, sdisp, recv, rcount, rdisp, nmsg)
    type(comm_t), intent(in) :: c
    real(wp), intent(in), contiguous, asynchronous, target :: send(:)
    integer, intent(in) :: scount(0:), sdisp(0:), rcount(0:), rdisp(0:)
    real(wp), intent(inout), contiguous, asynchronous, target :: recv(:)
    integer, intent(out) :: nmsg
    type(MPI_Request) :: req(2 * c%size)
    integer :: r, n
    n = 0
    nmsg = 0
    do r = 0, c%size - 1
       if (r == c%rank .or. rcount(r) == 0) cycle
       n = n + 1
       call MPI_Irecv(recv(rdisp(r) + 1), rcount(r), MPI_DOUBLE_PRECISION, r, &
            tag_exchange, handle(c), req(n))
    end do
    do r = 0, c%size - 1
       if (r == c%rank .or. scount(r) == 0) cycle
       n = n + 1
       nmsg = nmsg + 1
       call MPI_Isend(send(sdisp(r) + 1), scount(r), MPI_DOUBLE_PRECISION, r, &
            tag_exchange, handle(c), req(n))
    end do
    if (n > 0) call MPI_Waitall(n, req, MPI_STATUSES_IGNORE)
  end subroutine comm_exchange_real

  !> Broadcast the string s from rank `root`.
  subroutine comm_bcast_string(c, s, root)
    type(comm_t), intent(in) :: c
    character(len=*), intent(inout) :: s
    integer, intent(in) :: root
    if (c%size == 1) return
    call MPI_Bcast(s, len(s), MPI_CHARACTER, root, handle(c))
  end subroutine comm_bcast_string

  !> The MPI library's version string (MPI_Get_library_version).
  subroutine comm_library_version(version)
    character(len=*), intent(out) :: version
    character(len=MPI_MAX_LIBRARY_VERSION_STRING) :: v
    integer :: n
    call MPI_Get_library_version(v, n)
    version = v(1:min(n, len(version)))
  end subroutine comm_library_version
end module sph_comm_mpi

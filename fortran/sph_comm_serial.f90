!> The communication layer of the slab decomposition (sph_decomp) for a build
!> without MPI (meson option `mpi` off; sph_comm re-exports it): the same
!> interface as sph_comm_mpi, for one process only. A decomposition over one rank
!> (fcomm < 0) runs the decomposed code path with no peer, so the default
!> build tests it; an MPI communicator (fcomm >= 0) is refused with one message.
module sph_comm_serial
  use sph_kinds, only: wp, err_ok, err_setup
  implicit none
  private

  !> A communicator: rank and size (here always 0 and 1).
  type, public :: comm_t
     integer :: fcomm = 0
     integer :: rank = 0
     integer :: size = 1
  end type comm_t

  integer, parameter, public :: op_sum = 1, op_max = 2, op_min = 3
  logical, parameter, public :: comm_has_mpi = .false.

  public :: comm_attach, comm_allreduce_int, comm_allreduce_real, comm_allgather_real
  public :: comm_allgatherv_real, comm_exchange_real, comm_bcast_string, comm_library_version

contains

  !> Attach to the Fortran handle `fcomm` of an MPI communicator: only fcomm < 0 (one rank, no MPI) here.
  subroutine comm_attach(c, fcomm, ierr, errmsg)
    type(comm_t), intent(out) :: c
    integer, intent(in) :: fcomm
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    ierr = err_ok
    c%fcomm = fcomm
    if (fcomm >= 0) then
       ierr = err_setup
       errmsg = 'this sphdrive kernel was built without MPI: rebuild with meson option -Dmpi=true'
    end if
  end subroutine comm_attach

  subroutine comm_allreduce_int(c, a, op)
    type(comm_t), intent(in) :: c
    integer, intent(inout) :: a(:)
    integer, intent(in) :: op
    if (c%size < 0 .or. op < 0) a = 0   ! one rank: a is the result
  end subroutine comm_allreduce_int

  subroutine comm_allreduce_real(c, a, op)
    type(comm_t), intent(in) :: c
    real(wp), intent(inout) :: a(:)
    integer, intent(in) :: op
    if (c%size < 0 .or. op < 0) a = 0.0_wp
  end subroutine comm_allreduce_real

  !> recv(1 + r n : (r + 1) n) = send of rank r, n = size(send).
  subroutine comm_allgather_real(c, send, recv)
    type(comm_t), intent(in) :: c
    real(wp), intent(in) :: send(:)
    real(wp), intent(out) :: recv(:)
    if (c%size == 1) recv(1:size(send)) = send
  end subroutine comm_allgather_real

  !> Concatenation in rank order of send(1:counts(rank)) of every rank.
  subroutine comm_allgatherv_real(c, send, counts, recv)
    type(comm_t), intent(in) :: c
    real(wp), intent(in) :: send(:)
    integer, intent(in) :: counts(0:)
    real(wp), intent(out) :: recv(:)
    if (c%size == 1) recv(1:counts(0)) = send(1:counts(0))
  end subroutine comm_allgatherv_real

  !> Point-to-point exchange: send(sdisp(r)+1 : sdisp(r)+scount(r)) goes to rank r,
  !> recv(rdisp(r)+1 : ...) comes from rank r; counts known on both sides. Returns
  !> the messages sent.
  subroutine comm_exchange_real(c, send, scount, sdisp, recv, rcount, rdisp, nmsg)
    type(comm_t), intent(in) :: c
    real(wp), intent(in) :: send(:)
    integer, intent(in) :: scount(0:), sdisp(0:), rcount(0:), rdisp(0:)
    real(wp), intent(inout) :: recv(:)
    integer, intent(out) :: nmsg
    nmsg = 0
    if (c%size == 1 .and. scount(0) > 0) then
       recv(rdisp(0) + 1:rdisp(0) + rcount(0)) = send(sdisp(0) + 1:sdisp(0) + scount(0))
    end if
  end subroutine comm_exchange_real

  subroutine comm_bcast_string(c, s, root)
    type(comm_t), intent(in) :: c
    character(len=*), intent(inout) :: s
    integer, intent(in) :: root
    if (root < 0 .or. c%size < 0) s = ''
  end subroutine comm_bcast_string

  subroutine comm_library_version(version)
    character(len=*), intent(out) :: version
    version = 'none (built without MPI)'
  end subroutine comm_library_version
end module sph_comm_serial

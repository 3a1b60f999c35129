!> The handle table of the Python API: the only module state of the kernel.
!> Each entry points to a solver instance (sph_solver) allocated on its own, so
!> that growing the table never moves a run that is advancing (advance
!> releases the GIL: another Python thread may create a solver meanwhile).
!> Used by sph_api and sph_api_data, which f90wrap wraps; not wrapped itself.
module sph_handles
  use sph_kinds, only: err_ok, err_setup
  use sph_solver, only: solver_t, solver_require_ready
  implicit none
  private

  type, public :: solver_slot
     logical :: used = .false.
     type(solver_t), pointer :: s => null()
  end type solver_slot

  type(solver_slot), allocatable, target, save, public :: table(:)

  public :: handle_create, handle_destroy, valid_handle, ready, sized, unknown

contains

  !> A new solver instance; `handle` addresses it in every other call.
  subroutine handle_create(handle)
    integer, intent(out) :: handle
    type(solver_slot), allocatable :: grown(:)
    integer :: k
    if (.not. allocated(table)) allocate (table(4))
    do k = 1, size(table)
       if (.not. table(k)%used) then
          table(k)%used = .true.
          allocate (table(k)%s)
          handle = k
          return
       end if
    end do
    allocate (grown(2 * size(table)))
    grown(1:size(table)) = table
    call move_alloc(grown, table)
    handle = size(table) / 2 + 1
    table(handle)%used = .true.
    allocate (table(handle)%s)
  end subroutine handle_create

  !> Free the instance `handle` (its memory is released).
  subroutine handle_destroy(handle)
    integer, intent(in) :: handle
    if (.not. allocated(table)) return
    if (handle < 1 .or. handle > size(table)) return
    if (.not. table(handle)%used) return
    deallocate (table(handle)%s)
    table(handle)%used = .false.
  end subroutine handle_destroy

  logical function valid_handle(handle, ierr, errmsg) result(ok)
    integer, intent(in) :: handle
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    ierr = err_ok
    ok = allocated(table)
    if (ok) ok = handle >= 1 .and. handle <= size(table)
    if (ok) ok = table(handle)%used
    if (.not. ok) then
       ierr = err_setup
       write (errmsg, '(a,i0)') 'no solver instance with handle ', handle
    end if
  end function valid_handle

  logical function ready(handle, ierr, errmsg) result(ok)
    integer, intent(in) :: handle
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    ok = valid_handle(handle, ierr, errmsg)
    if (ok) ok = solver_require_ready(table(handle)%s, ierr, errmsg)
  end function ready

  !> A handle whose state holds n particles.
  logical function sized(handle, n, ierr, errmsg) result(ok)
    integer, intent(in) :: handle, n
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    ok = valid_handle(handle, ierr, errmsg)
    if (.not. ok) return
    ok = allocated(table(handle)%s%st%x)
    if (ok) ok = (table(handle)%s%st%np == n)
    if (.not. ok) then
       ierr = err_setup
       write (errmsg, '(a,i0,a,i0,a)') 'a field of ', n, ' values for ', table(handle)%s%st%np, &
            ' particles (allocate the particles first)'
    end if
  end function sized

  subroutine unknown(what, code, ierr, errmsg)
    character(len=*), intent(in) :: what
    integer, intent(in) :: code
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    ierr = err_setup
    write (errmsg, '(a,a,a,i0)') 'unknown ', what, ' code ', code
  end subroutine unknown
end module sph_handles

!> A solver instance's complete run state as two flat buffers (reals and
!> integers), for checkpoints that resume a run bit-identically: every array
!> and scalar that carries information from one step to the next, in slot
!> (cell) order, and the neighbour list itself, so that the resumed run sums
!> every pair term in the same order as the uninterrupted one. The configuration
!> and the prescribed motion are not included: the caller rebuilds them from the
!> run's inputs and checks them.
!>
!> Layout (version `checkpoint_version`): one walk over a fixed sequence of
!> items, shared by counting, packing and unpacking. An array item is its size
!> in the integer buffer (-1 when not allocated) followed by its values in the
!> buffer of its type.
module sph_checkpoint
  use sph_kinds, only: wp, err_ok, err_setup
  use sph_solver, only: solver_t
  implicit none
  private

  public :: checkpoint_sizes, checkpoint_pack, checkpoint_unpack

  !> Bump when the sequence of items changes. Version 5: the budget has the term
  !> `shift` (23 works); particle shifting (sph_shift) carries nothing from one step
  !> to the next. Version 6: the dynamic SPS coefficient `sps_cdyn` (an output field).
  !> Version 7: the budget's density-diffusion term (24 works).
  integer, parameter, public :: checkpoint_version = 7

  integer, parameter :: op_count = 0, op_pack = 1, op_unpack = 2

  type :: cursor
     integer :: op = op_count
     integer :: nr = 0, ni = 0        !< values walked so far
     logical :: bad = .false.         !< unpack: buffer too short or a size mismatch
  end type cursor

contains

  !> Lengths of the two buffers of `s`'s state.
  subroutine checkpoint_sizes(s, nr, ni)
    type(solver_t), intent(inout) :: s
    integer, intent(out) :: nr, ni
    real(wp) :: r(0)
    integer :: iv(0)
    type(cursor) :: c
    c%op = op_count
    call walk(s, c, r, iv)
    nr = c%nr
    ni = c%ni
  end subroutine checkpoint_sizes

  !> Copy the state of `s` into r and iv (sized by checkpoint_sizes).
  subroutine checkpoint_pack(s, r, iv)
    type(solver_t), intent(inout) :: s
    real(wp), intent(out) :: r(:)
    integer, intent(out) :: iv(:)
    type(cursor) :: c
    c%op = op_pack
    call walk(s, c, r, iv)
  end subroutine checkpoint_pack

  !> Replace the state of `s` (allocated and initialised for the same particles)
  !> by the one packed in r and iv.
  subroutine checkpoint_unpack(s, r, iv, ierr, errmsg)
    type(solver_t), intent(inout) :: s
    real(wp), intent(in) :: r(:)
    integer, intent(in) :: iv(:)
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    type(cursor) :: c
    real(wp), allocatable :: rw(:)
    integer, allocatable :: iw(:)
    ierr = err_setup
    if (size(iv) < 6) then
       errmsg = 'checkpoint: the integer buffer is too short'
       return
    end if
    if (iv(1) /= checkpoint_version) then
       write (errmsg, '(a,i0,a,i0)') 'checkpoint: layout version ', iv(1), ', this kernel reads ', &
            checkpoint_version
       return
    end if
    if (any(iv(2:5) /= [s%st%np, s%st%nb, s%st%nbf, s%st%nbfm])) then
       write (errmsg, '(a,4(1x,i0),a,4(1x,i0))') 'checkpoint: particle counts (np nb nbf nbfm)', iv(2:5), &
            ' differ from the run''s', s%st%np, s%st%nb, s%st%nbf, s%st%nbfm
       return
    end if
    rw = r
    iw = iv
    c%op = op_unpack
    call walk(s, c, rw, iw)
    if (c%bad .or. c%nr /= size(r) .or. c%ni /= size(iv)) then
       errmsg = 'checkpoint: the buffers do not match this kernel''s state layout'
       return
    end if
    s%ready = .true.
    ierr = err_ok
  end subroutine checkpoint_unpack

  !> The sequence of items (the layout). Order matters; append new items at the end
  !> and bump checkpoint_version.
  subroutine walk(s, c, r, iv)
    type(solver_t), intent(inout) :: s
    type(cursor), intent(inout) :: c
    real(wp), intent(inout) :: r(:)
    integer, intent(inout) :: iv(:)
    integer :: version, flag, k
    version = checkpoint_version
    call int_item(c, iv, version)
    associate (st => s%st, nl => s%wk%nl)
      ! counts first (checked before unpacking), then the scalars
      call int_item(c, iv, st%np); call int_item(c, iv, st%nb)
      call int_item(c, iv, st%nbf); call int_item(c, iv, st%nbfm)
      call int_item(c, iv, st%nstart); call int_item(c, iv, st%itime); call int_item(c, iv, st%nlost)
      call real_item(c, r, st%time); call real_item(c, r, st%dt); call real_item(c, r, st%dt1)
      call real_item(c, r, st%dt2); call real_item(c, r, st%dt_new); call real_item(c, r, st%visc_dt)
      call real_item(c, r, st%cs0); call real_item(c, r, st%x_period)
      call real_item(c, r, st%xmin_container); call real_item(c, r, st%xmax_container)
      call real_item(c, r, st%zmin_container)
      ! particle arrays (slot order) and boundary data (id order)
      call real_array(c, r, iv, st%x); call real_array(c, r, iv, st%z)
      call real_array(c, r, iv, st%u); call real_array(c, r, iv, st%w)
      call real_array(c, r, iv, st%rho); call real_array(c, r, iv, st%p)
      call real_array(c, r, iv, st%mass); call real_array(c, r, iv, st%cs); call real_array(c, r, iv, st%te)
      call int_array(c, iv, st%iflag); call int_array(c, iv, st%id)
      call int_array(c, iv, st%kind); call int_array(c, iv, st%slot)
      call real_array(c, r, iv, st%dudt); call real_array(c, r, iv, st%dwdt)
      call real_array(c, r, iv, st%drhodt); call real_array(c, r, iv, st%dtedt)
      call real_array(c, r, iv, st%xcor); call real_array(c, r, iv, st%zcor)
      call real_array(c, r, iv, st%xo); call real_array(c, r, iv, st%zo); call real_array(c, r, iv, st%uo)
      call real_array(c, r, iv, st%wo); call real_array(c, r, iv, st%rhoo); call real_array(c, r, iv, st%teo)
      call real_array(c, r, iv, st%dudt_m); call real_array(c, r, iv, st%dwdt_m)
      call real_array(c, r, iv, st%drhodt_m)
      call real_array(c, r, iv, st%um); call real_array(c, r, iv, st%wm); call real_array(c, r, iv, st%rhom)
      call real_array(c, r, iv, st%sps_xx); call real_array(c, r, iv, st%sps_xz)
      call real_array(c, r, iv, st%sps_zz)
      call real_array(c, r, iv, st%dudx); call real_array(c, r, iv, st%dudz)
      call real_array(c, r, iv, st%dwdx); call real_array(c, r, iv, st%dwdz)
      call real_array(c, r, iv, st%vort)
      call real_array(c, r, iv, st%l11); call real_array(c, r, iv, st%l12)
      call real_array(c, r, iv, st%l21); call real_array(c, r, iv, st%l22)
      call int_array(c, iv, st%bp_minus); call int_array(c, iv, st%bp_plus)
      call real_array(c, r, iv, st%bnx); call real_array(c, r, iv, st%bnz)
      call real_array(c, r, iv, st%bdb_minus); call real_array(c, r, iv, st%bdb_plus)
      call real_array(c, r, iv, st%xb0); call real_array(c, r, iv, st%zb0)
      ! the neighbour list as built (its order is the summation order)
      ! (a decomposed run stores it as invalid: rank 0's list holds its own particles only)
      flag = merge(1, 0, nl%valid .and. .not. s%wk%dc%active); call int_item(c, iv, flag)
      if (c%op == op_unpack) nl%valid = (flag == 1)
      call int_item(c, iv, nl%n); call int_item(c, iv, nl%mode)
      flag = merge(1, 0, nl%dbc); call int_item(c, iv, flag); nl%dbc = (flag == 1)
      call int_item(c, iv, nl%builds)
      call real_item(c, r, nl%rc); call real_item(c, r, nl%half_skin2)
      call real_item(c, r, nl%lx); call real_item(c, r, nl%half_lx)
      call int_array(c, iv, nl%first); call int_array(c, iv, nl%nfl); call int_array(c, iv, nl%j)
      call real_array(c, r, iv, nl%xref); call real_array(c, r, iv, nl%zref)
    end associate
    ! integrator history in the work space, and the solver's own flags
    call real_array(c, r, iv, s%wk%au); call real_array(c, r, iv, s%wk%aw)
    call real_array(c, r, iv, s%wk%arho)
    call int_item(c, iv, s%wk%reorders)
    flag = merge(1, 0, s%filter_pending); call int_item(c, iv, flag); s%filter_pending = (flag == 1)
    ! floating bodies (version 2)
    associate (fb => s%st%fb)
      call int_item(c, iv, fb%n)
      call int_array(c, iv, fb%first); call int_array(c, iv, fb%last); call int_array(c, iv, fb%body)
      call real_array(c, r, iv, fb%mass); call real_array(c, r, iv, fb%inertia)
      call real_array(c, r, iv, fb%friction)
      call real_array(c, r, iv, fb%xc); call real_array(c, r, iv, fb%zc); call real_array(c, r, iv, fb%u)
      call real_array(c, r, iv, fb%w); call real_array(c, r, iv, fb%om); call real_array(c, r, iv, fb%th)
      call real_array(c, r, iv, fb%xc0); call real_array(c, r, iv, fb%zc0); call real_array(c, r, iv, fb%u0)
      call real_array(c, r, iv, fb%w0); call real_array(c, r, iv, fb%om0); call real_array(c, r, iv, fb%th0)
      call real_array(c, r, iv, fb%fx); call real_array(c, r, iv, fb%fz); call real_array(c, r, iv, fb%tq)
      call real_array(c, r, iv, fb%fx0); call real_array(c, r, iv, fb%fz0); call real_array(c, r, iv, fb%tq0)
      call real_array(c, r, iv, fb%nfx); call real_array(c, r, iv, fb%nfz)
      call real_array(c, r, iv, fb%ox); call real_array(c, r, iv, fb%oz)
    end associate
    ! Riemann-solver SPH (version 3): evolved volume and mass, their start-of-step
    ! values and rates, and the lagged MUSCL gradients
    associate (st => s%st)
      call real_array(c, r, iv, st%vol); call real_array(c, r, iv, st%volo)
      call real_array(c, r, iv, st%dvoldt); call real_array(c, r, iv, st%masso)
      call real_array(c, r, iv, st%dmassdt); call real_array(c, r, iv, st%mass_ini)
      call real_matrix(c, r, iv, st%tvd_g); call real_matrix(c, r, iv, st%tvd_new)
    end associate
    ! energy budget accumulators (version 4, 23 terms from version 5; sph_budget, zero unless cfg%i_budget = 1)
    associate (bg => s%wk%bg)
      do k = 1, size(bg%work)
         call real_item(c, r, bg%work(k))
      end do
      call real_item(c, r, bg%t0); call real_item(c, r, bg%steps)
      call real_item(c, r, bg%mismatch); call real_item(c, r, bg%mismatch_rho)
    end associate
    ! the dynamic SPS coefficient of the last evaluation (version 5; an output field like
    ! the velocity gradients above: a resumed run reads the same field before its first step)
    call real_array(c, r, iv, s%st%sps_cdyn)
  end subroutine walk

  !> An allocatable real matrix: its two extents (-1: not allocated) in iv, its values in r.
  subroutine real_matrix(c, r, iv, a)
    type(cursor), intent(inout) :: c
    real(wp), intent(inout) :: r(:)
    integer, intent(inout) :: iv(:)
    real(wp), allocatable, intent(inout) :: a(:, :)
    integer :: n1, n2, n
    n1 = -1; n2 = -1
    if (allocated(a)) then
       n1 = size(a, 1); n2 = size(a, 2)
    end if
    call int_item(c, iv, n1)
    call int_item(c, iv, n2)
    n = max(n1, 0) * max(n2, 0)
    if (c%op == op_unpack) then
       if (c%bad) return
       if (n1 < 0) then
          if (allocated(a)) deallocate (a)
          return
       end if
       if (c%nr + n > size(r)) then
          c%bad = .true.
          return
       end if
       if (allocated(a)) then
          if (size(a, 1) /= n1 .or. size(a, 2) /= n2) deallocate (a)
       end if
       if (.not. allocated(a)) allocate (a(n1, n2))
       a = reshape(r(c%nr + 1:c%nr + n), [n1, n2])
    else if (c%op == op_pack .and. n > 0) then
       r(c%nr + 1:c%nr + n) = reshape(a, [n])
    end if
    c%nr = c%nr + n
  end subroutine real_matrix

  subroutine int_item(c, iv, v)
    type(cursor), intent(inout) :: c
    integer, intent(inout) :: iv(:)
    integer, intent(inout) :: v
    c%ni = c%ni + 1
    select case (c%op)
    case (op_pack); iv(c%ni) = v
    case (op_unpack)
       if (c%ni > size(iv)) then
          c%bad = .true.
       else
          v = iv(c%ni)
       end if
    end select
  end subroutine int_item

  subroutine real_item(c, r, v)
    type(cursor), intent(inout) :: c
    real(wp), intent(inout) :: r(:)
    real(wp), intent(inout) :: v
    c%nr = c%nr + 1
    select case (c%op)
    case (op_pack); r(c%nr) = v
    case (op_unpack)
       if (c%nr > size(r)) then
          c%bad = .true.
       else
          v = r(c%nr)
       end if
    end select
  end subroutine real_item

  !> An allocatable real array: its size (-1: not allocated) in iv, its values in r.
  subroutine real_array(c, r, iv, a)
    type(cursor), intent(inout) :: c
    real(wp), intent(inout) :: r(:)
    integer, intent(inout) :: iv(:)
    real(wp), allocatable, intent(inout) :: a(:)
    integer :: n
    n = -1
    if (allocated(a)) n = size(a)
    call int_item(c, iv, n)
    if (c%op == op_unpack) then
       if (c%bad) return
       if (n < 0) then
          if (allocated(a)) deallocate (a)
          return
       end if
       if (c%nr + n > size(r)) then
          c%bad = .true.
          return
       end if
       if (allocated(a)) then
          if (size(a) /= n) deallocate (a)
       end if
       if (.not. allocated(a)) allocate (a(n))
       a = r(c%nr + 1:c%nr + n)
    else if (c%op == op_pack .and. n > 0) then
       r(c%nr + 1:c%nr + n) = a
    end if
    c%nr = c%nr + max(n, 0)
  end subroutine real_array

  !> An allocatable integer array: its size (-1: not allocated), then its values, in iv.
  subroutine int_array(c, iv, a)
    type(cursor), intent(inout) :: c
    integer, intent(inout) :: iv(:)
    integer, allocatable, intent(inout) :: a(:)
    integer :: n
    n = -1
    if (allocated(a)) n = size(a)
    call int_item(c, iv, n)
    if (c%op == op_unpack) then
       if (c%bad) return
       if (n < 0) then
          if (allocated(a)) deallocate (a)
          return
       end if
       if (c%ni + n > size(iv)) then
          c%bad = .true.
          return
       end if
       if (allocated(a)) then
          if (size(a) /= n) deallocate (a)
       end if
       if (.not. allocated(a)) allocate (a(n))
       a = iv(c%ni + 1:c%ni + n)
    else if (c%op == op_pack .and. n > 0) then
       iv(c%ni + 1:c%ni + n) = a
    end if
    c%ni = c%ni + max(n, 0)
  end subroutine int_array
end module sph_checkpoint

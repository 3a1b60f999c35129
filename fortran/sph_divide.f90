!> Cell grid and cell order (SPHysics ini_divide/divide; docs/spec/numerics.md §neighbours).
!>
!> The active particles are binned into square cells of side >= the list
!> radius by a counting sort in O(N + cells). Cells are numbered with z
!> fastest, c = kz + (kx - 1) ncz, so that the three cells (kx, kz-1..kz+1) of
!> one column are consecutive: a flume is long in x and shallow in z, and the
!> neighbours of a particle then lie in three short runs of memory.
!> `reorder_state` permutes every per-particle array of the state into this
!> order (inactive particles last), so that the particles stay in cell order
!> between rebuilds; `id` and `slot` keep the original order for output.
module sph_divide
  use sph_kinds, only: wp, err_ok, err_capacity
  use sph_types, only: sph_state
  implicit none
  private

  type, public :: cell_grid
     integer :: n = 0                  !< active particles binned
     integer :: ncx = 0, ncz = 0, ncell = 0
     real(wp) :: xmin = 0.0_wp, zmin = 0.0_wp
     real(wp) :: side = 0.0_wp         !< cell side in z
     real(wp) :: side_x = 0.0_wp       !< cell side in x (side, or period/ncx when periodic)
     logical :: periodic = .false.     !< X-periodic: cells wrap in x
     real(wp) :: lx = 0.0_wp           !< period length [m] (0 when not periodic)
     integer, allocatable :: cell_start(:)  !< binned positions of cell c: cell_start(c) .. cell_start(c+1)-1
     integer, allocatable :: order(:)       !< binned position -> slot
     integer, allocatable :: pcell(:)       !< slot -> cell (0 when inactive)
  end type cell_grid

  !> Cell-count limit per particle: guards memory if a particle flies away.
  integer, parameter :: max_cells_per_particle = 64
  integer, parameter :: min_cell_budget = 4000000

  public :: bin_particles, cell_column, reorder_state, ensure_int, ensure_real

contains

  !> Column index jxx of the grid, wrapped when periodic; 0 when outside.
  pure integer function cell_column(cg, jxx) result(jx)
    type(cell_grid), intent(in) :: cg
    integer, intent(in) :: jxx
    jx = jxx
    if (cg%periodic) then
       if (jx < 1) jx = jx + cg%ncx
       if (jx > cg%ncx) jx = jx - cg%ncx
    else if (jx < 1 .or. jx > cg%ncx) then
       jx = 0
    end if
  end function cell_column

  !> Bin the particles with `active(s) /= 0` into cells of side >= `side`,
  !> covering their bounding box padded by `pad`. With `period > 0` the x
  !> range is [x0, x0 + period) split into whole cells of side >= `side`.
  subroutine bin_particles(cg, x, z, active, side, pad, x0, period, ierr, errmsg)
    type(cell_grid), intent(inout) :: cg
    real(wp), intent(in) :: x(:), z(:)
    integer, intent(in) :: active(:)
    real(wp), intent(in) :: side, pad, x0, period
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    integer :: i, n, np, c, s, kx, kz
    real(wp) :: xmax, zmax, xmin, zmin

    ierr = err_ok
    np = size(x)
    xmin = huge(1.0_wp); zmin = huge(1.0_wp)
    xmax = -huge(1.0_wp); zmax = -huge(1.0_wp)
    n = 0
    do i = 1, np
       if (active(i) /= 0) then
          n = n + 1
          xmin = min(xmin, x(i)); xmax = max(xmax, x(i))
          zmin = min(zmin, z(i)); zmax = max(zmax, z(i))
       end if
    end do
    cg%n = n
    cg%side = side
    call ensure_int(cg%pcell, np)
    cg%pcell(1:np) = 0
    if (n == 0) then
       cg%ncx = 0; cg%ncz = 0; cg%ncell = 0
       call ensure_int(cg%cell_start, 1)
       cg%cell_start(1) = 1
       return
    end if
    cg%zmin = zmin - pad
    cg%ncz = int((zmax + pad - cg%zmin) / side) + 1
    cg%periodic = (period > 0.0_wp)
    if (cg%periodic) then
       cg%lx = period
       cg%xmin = x0
       cg%ncx = int(period / side)
       if (cg%ncx < 3) then
          ierr = err_capacity
          write (errmsg, '(a,es12.5,a,es12.5,a)') 'the X-periodic length ', period, &
               ' m is shorter than three cells of ', side, ' m (= the neighbour radius): not supported'
          return
       end if
       cg%side_x = period / cg%ncx
    else
       cg%lx = 0.0_wp
       cg%xmin = xmin - pad
       cg%ncx = int((xmax + pad - cg%xmin) / side) + 1
       cg%side_x = side
    end if
    if (real(cg%ncx, wp) * real(cg%ncz, wp) > real(max(min_cell_budget, max_cells_per_particle * n), wp)) then
       ierr = err_capacity
       write (errmsg, '(a,i0,a,i0,a)') 'cell grid of ', cg%ncx, ' x ', cg%ncz, &
            ' cells is too large: particles have spread far outside the domain'
       return
    end if
    cg%ncell = cg%ncx * cg%ncz
    call ensure_int(cg%cell_start, cg%ncell + 1)
    call ensure_int(cg%order, n)

    ! Counting sort by cell c = kz + (kx-1)*ncz; within a cell, slots keep their order.
    cg%cell_start(1:cg%ncell + 1) = 0
    do i = 1, np
       if (active(i) /= 0) then
          kx = min(max(int((x(i) - cg%xmin) / cg%side_x) + 1, 1), cg%ncx)
          kz = int((z(i) - cg%zmin) / side) + 1
          c = kz + (kx - 1) * cg%ncz
          cg%pcell(i) = c
          cg%cell_start(c + 1) = cg%cell_start(c + 1) + 1
       end if
    end do
    cg%cell_start(1) = 1
    do c = 1, cg%ncell
       cg%cell_start(c + 1) = cg%cell_start(c + 1) + cg%cell_start(c)
    end do
    ! Fill: cell_start(c) is used as a cursor, then shifted back.
    do i = 1, np
       c = cg%pcell(i)
       if (c > 0) then
          s = cg%cell_start(c)
          cg%order(s) = i
          cg%cell_start(c) = s + 1
       end if
    end do
    do c = cg%ncell, 1, -1
       cg%cell_start(c + 1) = cg%cell_start(c)
    end do
    cg%cell_start(1) = 1
  end subroutine bin_particles

  !> Permute every per-particle array of `st` into the binned order of `cg`
  !> (the inactive particles after the active ones, in their slot order) and
  !> update id/slot; `extra` are further per-slot work arrays (may be empty)
  !> and `perm` a work array. Afterwards the binning is the identity order.
  subroutine reorder_state(st, cg, perm, tmp, itmp)
    type(sph_state), intent(inout) :: st
    type(cell_grid), intent(inout) :: cg
    integer, allocatable, intent(inout) :: perm(:), itmp(:)
    real(wp), allocatable, intent(inout) :: tmp(:)
    integer :: s, n, np

    np = st%np
    n = cg%n
    call ensure_int(perm, np)
    call ensure_int(itmp, np)
    call ensure_real(tmp, np)
    perm(1:n) = cg%order(1:n)
    do s = 1, np
       if (cg%pcell(s) == 0) then
          n = n + 1
          perm(n) = s
       end if
    end do
    call permute_r(st%x); call permute_r(st%z); call permute_r(st%u); call permute_r(st%w)
    call permute_r(st%rho); call permute_r(st%p); call permute_r(st%mass); call permute_r(st%cs)
    call permute_r(st%te)
    call permute_i(st%iflag); call permute_i(st%id); call permute_i(st%kind)
    call permute_r(st%dudt); call permute_r(st%dwdt); call permute_r(st%drhodt); call permute_r(st%dtedt)
    call permute_r(st%xcor); call permute_r(st%zcor)
    call permute_r(st%xo); call permute_r(st%zo); call permute_r(st%uo); call permute_r(st%wo)
    call permute_r(st%rhoo); call permute_r(st%teo)
    call permute_r(st%dudt_m); call permute_r(st%dwdt_m); call permute_r(st%drhodt_m)
    call permute_r(st%um); call permute_r(st%wm); call permute_r(st%rhom)
    call permute_r(st%sps_xx); call permute_r(st%sps_xz); call permute_r(st%sps_zz)
    call permute_r(st%dudx); call permute_r(st%dudz); call permute_r(st%dwdx); call permute_r(st%dwdz)
    call permute_r(st%vort)
    call permute_r(st%l11); call permute_r(st%l12); call permute_r(st%l21); call permute_r(st%l22)
    call permute_r(st%sps_cdyn)
    if (size(st%vol) == np) then
       call permute_r(st%vol); call permute_r(st%volo); call permute_r(st%dvoldt); call permute_r(st%masso)
       call permute_r(st%dmassdt); call permute_r(st%mass_ini)
       do s = 1, 8
          call permute_row(st%tvd_g, s)
       end do
    end if
    do s = 1, np
       st%slot(st%id(s)) = s
    end do
    ! The binning in the new order: cell_start is unchanged, order is the identity.
    itmp(1:np) = cg%pcell(perm(1:np))
    cg%pcell(1:np) = itmp(1:np)
    do s = 1, cg%n
       cg%order(s) = s
    end do
  contains
    subroutine permute_r(a)
      real(wp), intent(inout) :: a(:)
      integer :: k
      !$omp parallel do schedule(static)
      do k = 1, np
         tmp(k) = a(perm(k))
      end do
      !$omp end parallel do
      a(1:np) = tmp(1:np)
    end subroutine permute_r
    subroutine permute_row(a, r)
      real(wp), intent(inout) :: a(:, :)
      integer, intent(in) :: r
      integer :: k
      do k = 1, np
         tmp(k) = a(r, perm(k))
      end do
      a(r, 1:np) = tmp(1:np)
    end subroutine permute_row
    subroutine permute_i(a)
      integer, intent(inout) :: a(:)
      integer :: k
      do k = 1, np
         itmp(k) = a(perm(k))
      end do
      a(1:np) = itmp(1:np)
    end subroutine permute_i
  end subroutine reorder_state

  !> Make `a` hold at least n elements (contents are lost when it grows).
  subroutine ensure_int(a, n)
    integer, allocatable, intent(inout) :: a(:)
    integer, intent(in) :: n
    if (allocated(a)) then
       if (size(a) >= n) return
       deallocate (a)
    end if
    allocate (a(max(n, 1)))
  end subroutine ensure_int

  !> Make `a` hold at least n elements (contents are lost when it grows).
  subroutine ensure_real(a, n)
    real(wp), allocatable, intent(inout) :: a(:)
    integer, intent(in) :: n
    if (allocated(a)) then
       if (size(a) >= n) return
       deallocate (a)
    end if
    allocate (a(max(n, 1)))
  end subroutine ensure_real
end module sph_divide

!> Cell list on a 2h grid (SPHysics ini_divide/divide; sphysics_reference.md §2.6).
!>
!> Rebuilt from scratch at every evaluation in O(N + cells) by a counting
!> sort. Particles are stored sorted by cell (`order`), and the positions are
!> copied into sorted arrays so that the pair loop walks memory linearly.
module sph_divide
  use sph_kinds, only: wp, err_ok, err_capacity
  implicit none
  private

  type, public :: cell_list
     integer :: n = 0                  !< particles in the list
     integer :: ncx = 0, ncz = 0, ncell = 0
     real(wp) :: xmin = 0.0_wp, zmin = 0.0_wp
     real(wp) :: side = 0.0_wp         !< cell side in z, 2h
     real(wp) :: side_x = 0.0_wp       !< cell side in x (2h, or period/ncx when periodic)
     logical :: periodic = .false.     !< X-periodic: cells wrap in x
     real(wp) :: lx = 0.0_wp           !< period length [m]
     integer, allocatable :: cell_start(:)  !< sorted slots of cell c: cell_start(c) .. cell_start(c+1)-1
     integer, allocatable :: order(:)       !< sorted slot -> particle index
     integer, allocatable :: pcx(:), pcz(:) !< sorted slot -> cell column / row
     real(wp), allocatable :: xs(:), zs(:)  !< positions in sorted order
     integer, allocatable :: pcell(:)       !< particle -> cell (work array)
  end type cell_list

  !> Cell-count limit per particle: guards memory if a particle flies away.
  integer, parameter :: max_cells_per_particle = 64
  integer, parameter :: min_cell_budget = 4000000

  public :: divide, cell_column, neighbour_cells

contains

  !> Column index jxx of the cell grid, wrapped when periodic; 0 when outside.
  pure integer function cell_column(cl, jxx) result(jx)
    type(cell_list), intent(in) :: cl
    integer, intent(in) :: jxx
    jx = jxx
    if (cl%periodic) then
       if (jx < 1) jx = jx + cl%ncx
       if (jx > cl%ncx) jx = jx - cl%ncx
    else if (jx < 1 .or. jx > cl%ncx) then
       jx = 0
    end if
  end function cell_column

  !> The (up to 9) cells around the cell of sorted slot si, itself included,
  !> wrapped in x when periodic: the search range of a gather over neighbours.
  pure subroutine neighbour_cells(cl, si, cells, ncells)
    type(cell_list), intent(in) :: cl
    integer, intent(in) :: si
    integer, intent(out) :: cells(9)
    integer, intent(out) :: ncells
    integer :: jz, jxx, jx
    ncells = 0
    cells = 0
    do jz = max(cl%pcz(si) - 1, 1), min(cl%pcz(si) + 1, cl%ncz)
       do jxx = cl%pcx(si) - 1, cl%pcx(si) + 1
          jx = cell_column(cl, jxx)
          if (jx < 1) cycle
          ncells = ncells + 1
          cells(ncells) = jx + (jz - 1) * cl%ncx
       end do
    end do
  end subroutine neighbour_cells

  !> Bin the particles `i` with `active(i) /= 0` into cells of side `side`,
  !> covering their bounding box padded by `pad`. With `period > 0` the x
  !> range is [x0, x0 + period) split into whole cells of side >= `side`.
  subroutine divide(cl, x, z, active, side, pad, x0, period, ierr, errmsg)
    type(cell_list), intent(inout) :: cl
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
    cl%n = n
    cl%side = side
    if (n == 0) then
       cl%ncx = 0; cl%ncz = 0; cl%ncell = 0
       call ensure_int(cl%cell_start, 1)
       cl%cell_start(1) = 1
       return
    end if
    cl%zmin = zmin - pad
    cl%ncz = int((zmax + pad - cl%zmin) / side) + 1
    cl%periodic = (period > 0.0_wp)
    if (cl%periodic) then
       cl%lx = period
       cl%xmin = x0
       cl%ncx = int(period / side)
       if (cl%ncx < 3) then
          ierr = err_capacity
          write (errmsg, '(a,es12.5,a,es12.5,a)') 'the X-periodic length ', period, &
               ' m is shorter than three cells of ', side, ' m (= 2h): not supported'
          return
       end if
       cl%side_x = period / cl%ncx
    else
       cl%lx = 0.0_wp
       cl%xmin = xmin - pad
       cl%ncx = int((xmax + pad - cl%xmin) / side) + 1
       cl%side_x = side
    end if
    if (real(cl%ncx, wp) * real(cl%ncz, wp) > real(max(min_cell_budget, max_cells_per_particle * n), wp)) then
       ierr = err_capacity
       write (errmsg, '(a,i0,a,i0,a)') 'cell grid of ', cl%ncx, ' x ', cl%ncz, &
            ' cells is too large: particles have spread far outside the domain'
       return
    end if
    cl%ncell = cl%ncx * cl%ncz

    call ensure_int(cl%cell_start, cl%ncell + 1)
    call ensure_int(cl%order, n)
    call ensure_int(cl%pcx, n)
    call ensure_int(cl%pcz, n)
    call ensure_real(cl%xs, n)
    call ensure_real(cl%zs, n)
    call ensure_int(cl%pcell, np)

    ! Counting sort by cell index c = kx + (kz-1)*ncx.
    cl%cell_start(1:cl%ncell + 1) = 0
    do i = 1, np
       if (active(i) /= 0) then
          kx = min(max(int((x(i) - cl%xmin) / cl%side_x) + 1, 1), cl%ncx)
          kz = int((z(i) - cl%zmin) / side) + 1
          c = kx + (kz - 1) * cl%ncx
          cl%pcell(i) = c
          cl%cell_start(c + 1) = cl%cell_start(c + 1) + 1
       end if
    end do
    cl%cell_start(1) = 1
    do c = 1, cl%ncell
       cl%cell_start(c + 1) = cl%cell_start(c + 1) + cl%cell_start(c)
    end do
    ! Fill: cell_start(c) is used as a cursor, then shifted back.
    do i = 1, np
       if (active(i) /= 0) then
          c = cl%pcell(i)
          s = cl%cell_start(c)
          cl%order(s) = i
          cl%cell_start(c) = s + 1
       end if
    end do
    do c = cl%ncell, 1, -1
       cl%cell_start(c + 1) = cl%cell_start(c)
    end do
    cl%cell_start(1) = 1
    do s = 1, n
       i = cl%order(s)
       c = cl%pcell(i)
       cl%pcz(s) = (c - 1) / cl%ncx + 1
       cl%pcx(s) = c - (cl%pcz(s) - 1) * cl%ncx
       cl%xs(s) = x(i)
       cl%zs(s) = z(i)
    end do
  end subroutine divide

  subroutine ensure_int(a, n)
    integer, allocatable, intent(inout) :: a(:)
    integer, intent(in) :: n
    if (allocated(a)) then
       if (size(a) >= n) return
       deallocate (a)
    end if
    allocate (a(max(n, 1)))
  end subroutine ensure_int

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

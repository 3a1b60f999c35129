!> Kinds and mathematical constants shared by every sphdrive module.
module sph_kinds
  use, intrinsic :: iso_fortran_env, only: real64
  implicit none
  private

  !> Working precision: everything in the kernel is double precision.
  integer, parameter, public :: wp = real64
  real(wp), parameter, public :: pi = 3.14159265358979323846_wp

  !> Error codes returned in `ierr` by every API routine.
  integer, parameter, public :: err_ok = 0
  integer, parameter, public :: err_setup = 1        !< invalid configuration or state
  integer, parameter, public :: err_instability = 2  !< NaN, density out of range, dt collapse, mass loss
  integer, parameter, public :: err_capacity = 3     !< an internal size limit was exceeded
end module sph_kinds

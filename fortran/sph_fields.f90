!> Access by code: the per-particle arrays of a state and the components of a
!> configuration, for the Python layer (sph_api_data). Code k of a table is
!> its k-th name; the names are those of the derived-type components, and
!> Python reads them from here (sph_api_data::name_of), so both sides agree.
module sph_fields
  use sph_kinds, only: wp
  use sph_types, only: sph_config, sph_state
  implicit none
  private
  public :: real_field, int_field, config_set_int, config_set_real, config_get_int, config_get_real

  !> The names, in code order: code k of a table is its k-th name.
  character(len=20), parameter, public :: real_field_names(27) = [character(len=20) :: 'x', 'z', &
       'u', 'w', 'rho', 'p', 'mass', 'cs', 'te', 'dudt', 'dwdt', 'drhodt', 'dtedt', 'xcor', &
       'zcor', 'dudx', 'dudz', 'dwdx', 'dwdz', 'vort', 'sps_xx', 'sps_xz', 'sps_zz', 'l11', 'l12', &
       'l21', 'l22']
  character(len=20), parameter, public :: int_field_names(3) = [character(len=20) :: 'iflag', &
       'kind', 'id']
  character(len=20), parameter, public :: config_int_names(13) = [character(len=20) :: 'i_kernel', &
       'i_algorithm', 'i_density_filter', 'ndt_filter', 'i_kernel_correction', 'i_viscos', &
       'i_eos', 'ibc', 'ndt_dbc', 'lattice', 'ivar_dt', 'i_periodic_x', 'ndt_verlet']
  character(len=20), parameter, &
       public :: config_real_names(20) = [character(len=20) :: 'viscos_val', 'h_swl', 'coef', &
       'b_tait', 'gamma', 'rho0', 'eps', 'visc_wall', 'dx', 'dz', 'h', 'dt', 'cfl', 'g', 'te0', &
       'rho_min_ratio', 'rho_max_ratio', 'dt_min', 'max_lost_fraction', 'skin']

contains

  !> The per-particle real array with code `code` of `st` (slot order); null if unknown.
  function real_field(st, code) result(p)
    type(sph_state), intent(in), target :: st
    integer, intent(in) :: code
    character(len=20) :: name
    real(wp), pointer :: p(:)
    p => null()
    name = ''
    if (code >= 1 .and. code <= size(real_field_names)) name = real_field_names(code)
    select case (trim(name))
    case ('x'); p => st%x
    case ('z'); p => st%z
    case ('u'); p => st%u
    case ('w'); p => st%w
    case ('rho'); p => st%rho
    case ('p'); p => st%p
    case ('mass'); p => st%mass
    case ('cs'); p => st%cs
    case ('te'); p => st%te
    case ('dudt'); p => st%dudt
    case ('dwdt'); p => st%dwdt
    case ('drhodt'); p => st%drhodt
    case ('dtedt'); p => st%dtedt
    case ('xcor'); p => st%xcor
    case ('zcor'); p => st%zcor
    case ('dudx'); p => st%dudx
    case ('dudz'); p => st%dudz
    case ('dwdx'); p => st%dwdx
    case ('dwdz'); p => st%dwdz
    case ('vort'); p => st%vort
    case ('sps_xx'); p => st%sps_xx
    case ('sps_xz'); p => st%sps_xz
    case ('sps_zz'); p => st%sps_zz
    case ('l11'); p => st%l11
    case ('l12'); p => st%l12
    case ('l21'); p => st%l21
    case ('l22'); p => st%l22
    end select
  end function real_field

  !> The per-particle integer array with code `code` of `st` (slot order); null if unknown.
  function int_field(st, code) result(p)
    type(sph_state), intent(in), target :: st
    integer, intent(in) :: code
    character(len=20) :: name
    integer, pointer :: p(:)
    p => null()
    name = ''
    if (code >= 1 .and. code <= size(int_field_names)) name = int_field_names(code)
    select case (trim(name))
    case ('iflag'); p => st%iflag
    case ('kind'); p => st%kind
    case ('id'); p => st%id
    end select
  end function int_field

  !> Set integer component with code `code` of `cfg`; ok = .false. if there is none.
  subroutine config_set_int(cfg, code, v, ok)
    type(sph_config), intent(inout) :: cfg
    integer, intent(in) :: code
    integer, intent(in) :: v
    logical, intent(out) :: ok
    character(len=20) :: name
    ok = .true.
    name = ''
    if (code >= 1 .and. code <= size(config_int_names)) name = config_int_names(code)
    select case (trim(name))
    case ('i_kernel'); cfg%i_kernel = v
    case ('i_algorithm'); cfg%i_algorithm = v
    case ('i_density_filter'); cfg%i_density_filter = v
    case ('ndt_filter'); cfg%ndt_filter = v
    case ('i_kernel_correction'); cfg%i_kernel_correction = v
    case ('i_viscos'); cfg%i_viscos = v
    case ('i_eos'); cfg%i_eos = v
    case ('ibc'); cfg%ibc = v
    case ('ndt_dbc'); cfg%ndt_dbc = v
    case ('lattice'); cfg%lattice = v
    case ('ivar_dt'); cfg%ivar_dt = v
    case ('i_periodic_x'); cfg%i_periodic_x = v
    case ('ndt_verlet'); cfg%ndt_verlet = v
    case default; ok = .false.
    end select
  end subroutine config_set_int

  !> Integer component with code `code` of `cfg`; ok = .false. if there is none.
  subroutine config_get_int(cfg, code, v, ok)
    type(sph_config), intent(in) :: cfg
    integer, intent(in) :: code
    integer, intent(out) :: v
    logical, intent(out) :: ok
    character(len=20) :: name
    ok = .true.
    v = 0
    name = ''
    if (code >= 1 .and. code <= size(config_int_names)) name = config_int_names(code)
    select case (trim(name))
    case ('i_kernel'); v = cfg%i_kernel
    case ('i_algorithm'); v = cfg%i_algorithm
    case ('i_density_filter'); v = cfg%i_density_filter
    case ('ndt_filter'); v = cfg%ndt_filter
    case ('i_kernel_correction'); v = cfg%i_kernel_correction
    case ('i_viscos'); v = cfg%i_viscos
    case ('i_eos'); v = cfg%i_eos
    case ('ibc'); v = cfg%ibc
    case ('ndt_dbc'); v = cfg%ndt_dbc
    case ('lattice'); v = cfg%lattice
    case ('ivar_dt'); v = cfg%ivar_dt
    case ('i_periodic_x'); v = cfg%i_periodic_x
    case ('ndt_verlet'); v = cfg%ndt_verlet
    case default; ok = .false.
    end select
  end subroutine config_get_int

  !> Set real component with code `code` of `cfg`; ok = .false. if there is none.
  subroutine config_set_real(cfg, code, v, ok)
    type(sph_config), intent(inout) :: cfg
    integer, intent(in) :: code
    real(wp), intent(in) :: v
    logical, intent(out) :: ok
    character(len=20) :: name
    ok = .true.
    name = ''
    if (code >= 1 .and. code <= size(config_real_names)) name = config_real_names(code)
    select case (trim(name))
    case ('viscos_val'); cfg%viscos_val = v
    case ('h_swl'); cfg%h_swl = v
    case ('coef'); cfg%coef = v
    case ('b_tait'); cfg%b_tait = v
    case ('gamma'); cfg%gamma = v
    case ('rho0'); cfg%rho0 = v
    case ('eps'); cfg%eps = v
    case ('visc_wall'); cfg%visc_wall = v
    case ('dx'); cfg%dx = v
    case ('dz'); cfg%dz = v
    case ('h'); cfg%h = v
    case ('dt'); cfg%dt = v
    case ('cfl'); cfg%cfl = v
    case ('g'); cfg%g = v
    case ('te0'); cfg%te0 = v
    case ('rho_min_ratio'); cfg%rho_min_ratio = v
    case ('rho_max_ratio'); cfg%rho_max_ratio = v
    case ('dt_min'); cfg%dt_min = v
    case ('max_lost_fraction'); cfg%max_lost_fraction = v
    case ('skin'); cfg%skin = v
    case default; ok = .false.
    end select
  end subroutine config_set_real

  !> Real component with code `code` of `cfg`; ok = .false. if there is none.
  subroutine config_get_real(cfg, code, v, ok)
    type(sph_config), intent(in) :: cfg
    integer, intent(in) :: code
    real(wp), intent(out) :: v
    logical, intent(out) :: ok
    character(len=20) :: name
    ok = .true.
    v = 0.0_wp
    name = ''
    if (code >= 1 .and. code <= size(config_real_names)) name = config_real_names(code)
    select case (trim(name))
    case ('viscos_val'); v = cfg%viscos_val
    case ('h_swl'); v = cfg%h_swl
    case ('coef'); v = cfg%coef
    case ('b_tait'); v = cfg%b_tait
    case ('gamma'); v = cfg%gamma
    case ('rho0'); v = cfg%rho0
    case ('eps'); v = cfg%eps
    case ('visc_wall'); v = cfg%visc_wall
    case ('dx'); v = cfg%dx
    case ('dz'); v = cfg%dz
    case ('h'); v = cfg%h
    case ('dt'); v = cfg%dt
    case ('cfl'); v = cfg%cfl
    case ('g'); v = cfg%g
    case ('te0'); v = cfg%te0
    case ('rho_min_ratio'); v = cfg%rho_min_ratio
    case ('rho_max_ratio'); v = cfg%rho_max_ratio
    case ('dt_min'); v = cfg%dt_min
    case ('max_lost_fraction'); v = cfg%max_lost_fraction
    case ('skin'); v = cfg%skin
    case default; ok = .false.
    end select
  end subroutine config_get_real
end module sph_fields

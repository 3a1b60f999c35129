!> Access by code: the per-particle arrays of a state and the components of a
!> configuration, for the Python layer (sph_api_data). Code k of a table is
!> its k-th name; the names are those of the derived-type components, and
!> Python reads them from here (sph_api_data::name_of), so both sides agree.
module sph_fields
  use sph_kinds, only: wp
  use sph_types, only: sph_config, sph_state
  implicit none
  private
  public :: real_field, int_field, config_int, config_real

  !> The names, in code order: code k of a table is its k-th name.
  character(len=20), parameter, public :: real_field_names(32) = [character(len=20) :: 'x', 'z', &
       'u', 'w', 'rho', 'p', 'mass', 'cs', 'te', 'dudt', 'dwdt', 'drhodt', 'dtedt', 'xcor', &
       'zcor', 'dudx', 'dudz', 'dwdx', 'dwdz', 'vort', 'sps_xx', 'sps_xz', 'sps_zz', 'l11', 'l12', &
       'l21', 'l22', &
       'vol', 'dvoldt', 'dmassdt', 'mass_ini', 'sps_cdyn']
  character(len=20), parameter, public :: int_field_names(3) = [character(len=20) :: 'iflag', &
       'kind', 'id']
  character(len=20), parameter, public :: config_int_names(22) = [character(len=20) :: 'i_kernel', &
       'i_algorithm', 'i_density_filter', 'ndt_filter', 'i_kernel_correction', 'i_viscos', &
       'i_eos', 'ibc', 'ndt_dbc', 'lattice', 'ivar_dt', 'i_periodic_x', 'ndt_verlet', 'i_compat', &
       'i_riemann', 'i_tvd', 'i_budget', 'i_shifting', 'shift_n', 'i_sps', 'i_density_diffusion', &
       'i_pressure_gradient']
  character(len=20), parameter, &
       public :: config_real_names(28) = [character(len=20) :: 'viscos_val', 'h_swl', 'coef', &
       'b_tait', 'gamma', 'rho0', 'eps', 'visc_wall', 'dx', 'dz', 'h', 'dt', 'cfl', 'g', 'te0', &
       'rho_min_ratio', 'rho_max_ratio', 'dt_min', 'max_lost_fraction', 'skin', &
       'beta_lim', 'shift_a', 'shift_r', 'shift_max', 'shift_fs', 'delta_sph', 'grad_det_lo', 'grad_det_hi']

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
    case ('vol'); p => st%vol
    case ('dvoldt'); p => st%dvoldt
    case ('dmassdt'); p => st%dmassdt
    case ('mass_ini'); p => st%mass_ini
    case ('sps_cdyn'); p => st%sps_cdyn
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

  !> The integer configuration component with code `code` of `cfg`; null if none.
  function config_int(cfg, code) result(p)
    type(sph_config), intent(in), target :: cfg
    integer, intent(in) :: code
    integer, pointer :: p
    character(len=20) :: cname
    p => null()
    cname = ''
    if (code >= 1 .and. code <= size(config_int_names)) cname = config_int_names(code)
    select case (trim(cname))
    case ('i_kernel'); p => cfg%i_kernel
    case ('i_algorithm'); p => cfg%i_algorithm
    case ('i_density_filter'); p => cfg%i_density_filter
    case ('ndt_filter'); p => cfg%ndt_filter
    case ('i_kernel_correction'); p => cfg%i_kernel_correction
    case ('i_viscos'); p => cfg%i_viscos
    case ('i_eos'); p => cfg%i_eos
    case ('ibc'); p => cfg%ibc
    case ('ndt_dbc'); p => cfg%ndt_dbc
    case ('lattice'); p => cfg%lattice
    case ('ivar_dt'); p => cfg%ivar_dt
    case ('i_periodic_x'); p => cfg%i_periodic_x
    case ('ndt_verlet'); p => cfg%ndt_verlet
    case ('i_compat'); p => cfg%i_compat
    case ('i_riemann'); p => cfg%i_riemann
    case ('i_tvd'); p => cfg%i_tvd
    case ('i_budget'); p => cfg%i_budget
    case ('i_shifting'); p => cfg%i_shifting
    case ('shift_n'); p => cfg%shift_n
    case ('i_sps'); p => cfg%i_sps
    case ('i_density_diffusion'); p => cfg%i_density_diffusion
    case ('i_pressure_gradient'); p => cfg%i_pressure_gradient
    end select
  end function config_int

  !> The real configuration component with code `code` of `cfg`; null if none.
  function config_real(cfg, code) result(p)
    type(sph_config), intent(in), target :: cfg
    integer, intent(in) :: code
    real(wp), pointer :: p
    character(len=20) :: cname
    p => null()
    cname = ''
    if (code >= 1 .and. code <= size(config_real_names)) cname = config_real_names(code)
    select case (trim(cname))
    case ('viscos_val'); p => cfg%viscos_val
    case ('h_swl'); p => cfg%h_swl
    case ('coef'); p => cfg%coef
    case ('b_tait'); p => cfg%b_tait
    case ('gamma'); p => cfg%gamma
    case ('rho0'); p => cfg%rho0
    case ('eps'); p => cfg%eps
    case ('visc_wall'); p => cfg%visc_wall
    case ('dx'); p => cfg%dx
    case ('dz'); p => cfg%dz
    case ('h'); p => cfg%h
    case ('dt'); p => cfg%dt
    case ('cfl'); p => cfg%cfl
    case ('g'); p => cfg%g
    case ('te0'); p => cfg%te0
    case ('rho_min_ratio'); p => cfg%rho_min_ratio
    case ('rho_max_ratio'); p => cfg%rho_max_ratio
    case ('dt_min'); p => cfg%dt_min
    case ('max_lost_fraction'); p => cfg%max_lost_fraction
    case ('skin'); p => cfg%skin
    case ('beta_lim'); p => cfg%beta_lim
    case ('shift_a'); p => cfg%shift_a
    case ('shift_r'); p => cfg%shift_r
    case ('shift_max'); p => cfg%shift_max
    case ('shift_fs'); p => cfg%shift_fs
    case ('delta_sph'); p => cfg%delta_sph
    case ('grad_det_lo'); p => cfg%grad_det_lo
    case ('grad_det_hi'); p => cfg%grad_det_hi
    end select
  end function config_real
end module sph_fields

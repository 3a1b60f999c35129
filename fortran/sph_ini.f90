!> Run set-up (SPHysics getdata/ini): validate the configuration, derive the
!> constants, and complete the particle state given its x, z, u, w, rho, mass.
module sph_ini
  use sph_kinds, only: wp, err_ok, err_setup
  use sph_types, only: sph_config, sph_state, kind_fixed, kind_moving, kind_floating, kind_fluid
  use sph_kernel, only: kernel_setup, kernel_is_valid
  use sph_eos, only: eos_is_supported, eos_cs0, eos_update, eos_ideal_gas
  use sph_ac, only: visc_artificial, visc_laminar_sps, kc_none, kc_gradient
  use sph_boundary, only: bc_dynamic, bc_repulsive, update_normals
  use sph_density_filter, only: filter_none, filter_mls
  use sph_step, only: sph_work, algo_predictor_corrector, algo_beeman, algo_symplectic
  use sph_riemann, only: riemann_none, riemann_conservative, riemann_nonconservative
  use sph_budget, only: budget_supported
  use sph_shift, only: shift_supported
  use sph_sps_dynamic, only: sps_static, sps_dynamic
  use sph_ac_modern, only: modern_supported
  implicit none
  private
  public :: state_allocate, state_initialise

contains

  !> Allocate every array of `st` for np particles, zeroed.
  subroutine state_allocate(st, np, nb, nbf, nbfm, ierr, errmsg)
    type(sph_state), intent(inout) :: st
    integer, intent(in) :: np, nb, nbf, nbfm
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    integer :: i

    ierr = err_ok
    if (np < 1 .or. nb < 0 .or. nbf < 0 .or. nbf > nbfm .or. nbfm > nb .or. nb > np) then
       ierr = err_setup
       write (errmsg, '(a,4(i0,a))') 'inconsistent particle counts: np = ', np, ', nb = ', nb, &
            ', nbf = ', nbf, ', nbfm = ', nbfm, ' (need 0 <= nbf <= nbfm <= nb <= np, np >= 1)'
       return
    end if
    st = sph_state()
    st%np = np; st%nb = nb; st%nbf = nbf; st%nbfm = nbfm
    allocate (st%x(np), st%z(np), st%u(np), st%w(np), source=0.0_wp)
    allocate (st%rho(np), st%p(np), st%mass(np), st%cs(np), st%te(np), source=0.0_wp)
    allocate (st%iflag(np), source=1)
    allocate (st%id(np), st%kind(np), st%slot(np), source=0)
    ! Slots start in the original order; the first step sorts them into cells.
    do i = 1, st%np
       st%id(i) = i
       st%slot(i) = i
       if (i <= st%nbf) then
          st%kind(i) = kind_fixed
       else if (i <= st%nbfm) then
          st%kind(i) = kind_moving
       else if (i <= st%nb) then
          st%kind(i) = kind_floating
       else
          st%kind(i) = kind_fluid
       end if
    end do
    allocate (st%dudt(np), st%dwdt(np), st%drhodt(np), st%dtedt(np), st%xcor(np), st%zcor(np), source=0.0_wp)
    allocate (st%xo(np), st%zo(np), st%uo(np), st%wo(np), st%rhoo(np), st%teo(np), source=0.0_wp)
    allocate (st%dudt_m(np), st%dwdt_m(np), st%drhodt_m(np), st%um(np), st%wm(np), st%rhom(np), source=0.0_wp)
    allocate (st%sps_xx(np), st%sps_xz(np), st%sps_zz(np), source=0.0_wp)
    allocate (st%dudx(np), st%dudz(np), st%dwdx(np), st%dwdz(np), st%vort(np), source=0.0_wp)
    allocate (st%l11(np), st%l22(np), source=1.0_wp)
    allocate (st%l12(np), st%l21(np), source=0.0_wp)
    allocate (st%bp_minus(nb), st%bp_plus(nb), source=0)
    allocate (st%bnx(nb), st%bnz(nb), st%bdb_minus(nb), st%bdb_plus(nb), st%xb0(nb), st%zb0(nb), source=0.0_wp)
    ! The Riemann-solver arrays are sized by state_initialise, for the runs that use them.
    allocate (st%vol(0), st%volo(0), st%dvoldt(0), st%masso(0), st%dmassdt(0), st%mass_ini(0))
    allocate (st%tvd_g(8, 0), st%tvd_new(8, 0))
    allocate (st%sps_cdyn(np), source=0.0_wp)
  end subroutine state_allocate

  !> Check the configuration, set kernel constants and c0, and finish the
  !> state: p and cs from rho through the EoS (the p column of IPART is
  !> recomputed, as in SPHysics), thermal energy TE0, container limits,
  !> boundary normals (iBC = 1) and the initial boundary positions.
  subroutine state_initialise(cfg, st, wk, ierr, errmsg)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(sph_work), intent(inout) :: wk
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    real(wp) :: vnorm

    call check_config(cfg, st, ierr, errmsg)
    if (ierr /= err_ok) return


    call kernel_setup(wk%kp, cfg%i_kernel, cfg%h)
    st%cs0 = eos_cs0(cfg)
    st%nstart = st%nb + 1
    if (cfg%ibc == bc_dynamic) st%nstart = 1
    st%iflag = 1
    st%te = 0.0_wp
    if (cfg%i_eos == eos_ideal_gas) st%te = cfg%te0
    call eos_update(cfg, st, 1, st%np)
    call riemann_initialise(cfg, st)
    st%xb0 = st%x(1:st%nb)
    st%zb0 = st%z(1:st%nb)
    ! The container is the extent of all particles at t = 0 (SPHysics getdata); with no
    ! boundary particles there are no walls to leave, and no limits. An X-periodic
    ! container ends one lattice spacing after the last boundary particle.
    st%x_period = 0.0_wp
    if (st%nb > 0) then
       st%xmin_container = minval(st%x)
       st%xmax_container = maxval(st%x)
       st%zmin_container = minval(st%z)
       if (cfg%i_periodic_x == 1) then
          vnorm = 1.0_wp
          if (cfg%lattice == 2) vnorm = 0.5_wp
          st%xmax_container = maxval(st%x(1:st%nb)) + vnorm * cfg%dx
          st%x_period = st%xmax_container - st%xmin_container
       end if
    else
       st%xmin_container = -huge(1.0_wp)
       st%xmax_container = huge(1.0_wp)
       st%zmin_container = -huge(1.0_wp)
    end if
    if (cfg%ibc == bc_repulsive .and. st%nb > 0) call update_normals(st, 1, st%nb, cfg%i_compat == 1)
    st%time = 0.0_wp
    st%itime = 0
    st%nlost = 0
    st%dt = cfg%dt
    st%dt_new = cfg%dt
    st%err_time = 0.0_wp; st%err_step = 0; st%err_particle = 0
  end subroutine state_initialise

  !> Riemann-solver SPH (docs/spec/riemann.md §riemann): size its arrays; the
  !> conservative formulation starts from V = m/rho and M = m (so e keeps its
  !> initial value and E = rho (e + |v|^2/2)); the MUSCL gradients start at zero.
  subroutine riemann_initialise(cfg, st)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    integer :: np
    np = st%np
    if (cfg%i_riemann == riemann_none) return
    deallocate (st%vol, st%volo, st%dvoldt, st%masso, st%dmassdt, st%mass_ini, st%tvd_g, st%tvd_new)
    allocate (st%vol(np), st%volo(np), st%dvoldt(np), st%masso(np), st%dmassdt(np), st%mass_ini(np), &
         source=0.0_wp)
    allocate (st%tvd_g(8, np), st%tvd_new(8, np), source=0.0_wp)
    st%vol = st%mass / st%rho
    st%volo = st%vol
    st%mass_ini = st%mass
    st%masso = st%mass
  end subroutine riemann_initialise

  !> Validate the configuration against what the solver implements.
  subroutine check_config(cfg, st, ierr, errmsg)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(in) :: st
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg

    ierr = err_setup
    if (.not. allocated(st%x)) then
       errmsg = 'the particle arrays have not been allocated'
    else if (.not. kernel_is_valid(cfg%i_kernel)) then
       write (errmsg, '(a,i0,a)') 'unknown kernel i_kernel = ', cfg%i_kernel, ' (expected 1, 2, 3 or 5)'
    else if (cfg%i_algorithm < algo_predictor_corrector .or. cfg%i_algorithm > algo_beeman) then
       write (errmsg, '(a,i0,a)') 'unknown time integrator i_algorithm = ', cfg%i_algorithm, ' (expected 1-4)'
    else if (.not. eos_is_supported(cfg%i_eos)) then
       write (errmsg, '(a,i0,a)') 'unknown equation of state i_EoS = ', cfg%i_eos, ' (expected 1, 2 or 3)'
    else if (cfg%ibc /= bc_dynamic .and. cfg%ibc /= bc_repulsive) then
       write (errmsg, '(a,i0,a)') 'unknown boundary condition iBC = ', cfg%ibc, ' (expected 1 or 2)'
    else if (cfg%i_viscos < visc_artificial .or. cfg%i_viscos > visc_laminar_sps) then
       write (errmsg, '(a,i0,a)') 'unknown viscosity treatment i_viscos = ', cfg%i_viscos, ' (expected 1-3)'
    else if (cfg%i_density_filter < filter_none .or. cfg%i_density_filter > filter_mls) then
       write (errmsg, '(a,i0,a)') 'unknown density filter i_densityFilter = ', cfg%i_density_filter, &
            ' (expected 0, 1 or 2)'
    else if (cfg%i_density_filter /= filter_none .and. cfg%ndt_filter < 1) then
       write (errmsg, '(a,i0)') 'ndt_FilterPerform must be >= 1, got ', cfg%ndt_filter
    else if (cfg%i_kernel_correction < kc_none .or. cfg%i_kernel_correction > kc_gradient) then
       write (errmsg, '(a,i0,a)') 'unknown kernel correction i_kernelcorrection = ', cfg%i_kernel_correction, &
            ' (expected 0, 1 or 2)'
    else if (cfg%i_periodic_x /= 0 .and. cfg%i_periodic_x /= 1) then
       write (errmsg, '(a,i0)') 'i_periodicOBs(1) must be 0 or 1, got ', cfg%i_periodic_x
    else if (cfg%i_periodic_x == 1 .and. st%nb == 0) then
       errmsg = 'an X-periodic domain needs boundary particles to define its length'
    else if (cfg%ibc == bc_repulsive .and. st%nb > 0 .and. &
         (any(st%bp_minus < 1) .or. any(st%bp_plus < 1) .or. any(st%bp_minus > st%np) &
         .or. any(st%bp_plus > st%np))) then
       errmsg = 'the repulsive boundary needs the NORMALS.init neighbour pointers of every boundary particle'
    else if (.not. (cfg%skin > 0.0_wp .and. cfg%skin <= 1.0_wp)) then
       write (errmsg, '(a,es12.5)') 'the neighbour-list skin must lie in (0, 1] (a fraction of 2h), got ', cfg%skin
    else if (.not. (cfg%h > 0.0_wp)) then
       write (errmsg, '(a,es12.5)') 'smoothing length h must be positive, got ', cfg%h
    else if (.not. (cfg%dt > 0.0_wp)) then
       write (errmsg, '(a,es12.5)') 'time step dt must be positive, got ', cfg%dt
    else if (.not. (cfg%cfl > 0.0_wp .and. cfg%cfl <= 1.0_wp)) then
       write (errmsg, '(a,es12.5)') 'CFL number must lie in (0, 1], got ', cfg%cfl
    else if (.not. (cfg%b_tait > 0.0_wp .and. cfg%rho0 > 0.0_wp .and. cfg%gamma > 0.0_wp) &
         .and. cfg%i_eos /= eos_ideal_gas) then
       write (errmsg, '(a,3es12.5)') 'EoS constants B, rho0, gamma must be positive, got ', &
            cfg%b_tait, cfg%rho0, cfg%gamma
    else if (cfg%i_riemann < riemann_none .or. cfg%i_riemann > riemann_nonconservative) then
       write (errmsg, '(a,i0,a)') 'unknown Riemann solver iRiemannSolver = ', cfg%i_riemann, ' (expected 0, 1 or 2)'
    else if (cfg%i_riemann /= riemann_none .and. cfg%i_viscos == visc_artificial) then
       errmsg = 'a Riemann solver cannot be combined with artificial viscosity (i_viscos = 1), as in SPHysics'
    else if (cfg%i_riemann /= riemann_none .and. cfg%i_density_filter /= filter_none) then
       errmsg = 'a Riemann solver runs without a density filter (SPHysics sets i_densityFilter = 0)'
    else if (cfg%i_riemann /= riemann_none .and. cfg%ibc /= bc_repulsive) then
       errmsg = 'the Riemann solvers need repulsive boundaries (iBC = 1), as in SPHysics'
    else if (cfg%i_riemann == riemann_conservative .and. cfg%i_viscos == visc_laminar_sps) then
       errmsg = 'the conservative Riemann solver cannot be combined with SPS (i_viscos = 3), as in SPHysics'
    else if (cfg%i_riemann == riemann_conservative .and. cfg%i_algorithm /= algo_predictor_corrector &
         .and. cfg%i_algorithm /= algo_symplectic) then
       errmsg = 'the conservative Riemann solver needs the predictor-corrector or symplectic integrator ' &
            //'(i_algorithm = 1 or 3), as in SPHysics'
    else if (cfg%i_riemann /= riemann_none .and. cfg%i_tvd /= 0 .and. cfg%i_tvd /= 1) then
       write (errmsg, '(a,i0)') 'iTVD must be 0 or 1, got ', cfg%i_tvd
    else if (cfg%i_riemann /= riemann_none .and. cfg%i_tvd == 1 .and. .not. (abs(cfg%beta_lim) < huge(1.0_wp))) then
       write (errmsg, '(a,es12.5)') 'the limiter beta_lim must be a finite number, got ', cfg%beta_lim
    else if (any(.not. (st%rho > 0.0_wp)) .or. any(.not. (st%mass > 0.0_wp))) then
       errmsg = 'every particle needs a positive density and mass'
    else if (len_trim(budget_supported(cfg)) > 0) then
       errmsg = budget_supported(cfg)
    else if (len_trim(shift_supported(cfg)) > 0) then
       errmsg = shift_supported(cfg)
    else if (cfg%i_sps /= sps_static .and. cfg%i_sps /= sps_dynamic) then
       write (errmsg, '(a,i0,a)') 'unknown SPS model i_sps = ', cfg%i_sps, ' (expected 0 static or 1 dynamic)'
    else if (cfg%i_sps == sps_dynamic .and. cfg%i_viscos /= visc_laminar_sps) then
       write (errmsg, '(a,i0)') 'the dynamic SPS model needs i_viscos = 3 (laminar + SPS), got ', cfg%i_viscos
    else if (len_trim(modern_supported(cfg)) > 0) then
       errmsg = modern_supported(cfg)
    else
       ierr = err_ok
    end if
  end subroutine check_config
end module sph_ini

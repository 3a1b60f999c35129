!> The derived types of a run: its configuration, its particle state and the
!> prescribed motion. The state is a structure of arrays sized at run time; a
!> solver instance (sph_solver) owns one of each. None of them crosses the
!> Python boundary: sph_api_data copies components in and out by code.
module sph_types
  use sph_kinds, only: wp
  implicit none
  private

  !> Run configuration: the INDAT parameters (docs/spec/formats.md §INDAT) the
  !> solver uses, plus sphdrive's own safety limits. Defaults are SPHysics'.
  type, public :: sph_config
     integer :: i_kernel = 2            !< 1 Gaussian, 2 quadratic, 3 cubic spline, 5 Wendland quintic
     integer :: i_algorithm = 1         !< 1 predictor-corrector
     integer :: i_density_filter = 0    !< 0 none, 1 Shepard
     integer :: ndt_filter = 30         !< filter period in steps
     integer :: i_kernel_correction = 0 !< 0 none
     integer :: i_viscos = 1            !< 1 artificial, 2 laminar
     real(wp) :: viscos_val = 0.1_wp    !< alpha (i_viscos = 1) or nu [m2/s]
     integer :: i_eos = 1               !< 1 Tait
     real(wp) :: h_swl = 1.0_wp         !< still-water depth used for B [m]
     real(wp) :: coef = 10.0_wp         !< coefficient of sound
     real(wp) :: b_tait = 0.0_wp        !< Tait B [Pa]
     real(wp) :: gamma = 7.0_wp         !< Tait exponent
     real(wp) :: rho0 = 1000.0_wp       !< reference density [kg/m3]
     real(wp) :: eps = 0.5_wp           !< XSPH epsilon (seed Eq. 7)
     integer :: ibc = 2                 !< 1 repulsive, 2 dynamic boundary particles
     real(wp) :: visc_wall = 0.0_wp     !< wall viscosity (repulsive BC)
     integer :: ndt_dbc = 1             !< DBC density-update period [steps]
     integer :: lattice = 1             !< 1 SC, 2 BCC
     real(wp) :: dx = 0.0_wp            !< particle spacing in x [m]
     real(wp) :: dz = 0.0_wp            !< particle spacing in z [m]
     real(wp) :: h = 0.0_wp             !< smoothing length [m]
     real(wp) :: dt = 1.0e-4_wp         !< initial (or fixed) time step [s]
     integer :: ivar_dt = 1             !< 1 variable time step (docs/spec/numerics.md §timestep)
     real(wp) :: cfl = 0.2_wp           !< CFL number
     real(wp) :: g = 9.81_wp            !< gravity magnitude [m/s2], acting in -z
     integer :: i_periodic_x = 0        !< 1: X-periodic domain
     integer :: ndt_verlet = 40         !< Verlet: every n-th step is an Euler step
     real(wp) :: te0 = 0.0_wp           !< initial thermal energy (ideal gas) [J/kg]
     !> 0: correct (sphdrive's default); 1: reproduce the original SPHysics' recorded
     !> defects (docs/spec/compat.md §defects), for side-by-side comparisons.
     integer :: i_compat = 0
     ! Safety limits of sphdrive (not in SPHysics).
     real(wp) :: rho_min_ratio = 0.5_wp   !< instability if rho < ratio*rho0
     real(wp) :: rho_max_ratio = 2.0_wp   !< instability if rho > ratio*rho0
     real(wp) :: dt_min = 1.0e-10_wp      !< instability if the time step falls below [s]
     real(wp) :: max_lost_fraction = 0.5_wp !< instability if more fluid than this fraction left the domain
     ! Neighbour list of sphdrive (not in SPHysics): radius (1 + skin) 2h, rebuilt when a
     ! particle has moved more than half the skin since the last build.
     real(wp) :: skin = 0.1_wp            !< skin as a fraction of the support 2h
     ! Riemann-solver SPH (docs/spec/riemann.md §riemann).
     integer :: i_riemann = 0           !< 0 none, 1 conservative (Vila), 2 non-conservative (Parshikov)
     integer :: i_tvd = 0               !< 1: MUSCL reconstruction with the beta-minmod limiter
     real(wp) :: beta_lim = 1.0_wp      !< limiter beta
     !> Energy budget diagnostic (sph_budget; issue 16): 0 off, 1 on (one extra pair loop per step).
     integer :: i_budget = 0
     !> Particle shifting (sph_shift; issue 16): 0 off, 1 with the ALE corrections, 2 positions only.
     integer :: i_shifting = 0
     real(wp) :: shift_a = 2.0_wp       !< Fickian coefficient A of D = A h |u| dt (Skillen et al. 2013)
     real(wp) :: shift_r = 0.2_wp       !< anti-clustering R (Lind et al. 2012)
     integer :: shift_n = 4             !< anti-clustering exponent n (Lind et al. 2012)
     real(wp) :: shift_max = 0.1_wp     !< cap of |dr| per step, a fraction of dx
     real(wp) :: shift_fs = 1.5_wp      !< free surface where div r < shift_fs (2-D bulk: 2)
     !> SPS model of i_viscos = 3 (sph_sps_dynamic; issue 16): 0 static C_s = 0.12, 1 dynamic.
     integer :: i_sps = 0
     ! Low-dissipation ("modern") scheme (sph_ac_modern; issue 16 item 2).
     integer :: i_density_diffusion = 0 !< 0 none, 1 delta-SPH (Molteni-Colagrossi + Fourtakas hydrostatic)
     real(wp) :: delta_sph = 0.1_wp      !< delta of the density diffusion
     integer :: i_pressure_gradient = 0 !< 0 SPHysics (seed Eq. 5), 1 symmetric corrected, 2 difference form
     real(wp) :: grad_det_lo = 0.5_wp    !< corrected gradient: det M at or below which L = I (free surface)
     real(wp) :: grad_det_hi = 0.8_wp    !< ... at or above which L = M^-1 (blended between)
  end type sph_config

  !> Particle classes (`sph_state%kind`), from the SPHysics index ranges of the
  !> original order: 1..nbf fixed boundary, ..nbfm forced moving boundary,
  !> ..nb floating, nb+1..np fluid.
  integer, parameter, public :: kind_fixed = 1
  integer, parameter, public :: kind_moving = 2
  integer, parameter, public :: kind_floating = 3
  integer, parameter, public :: kind_fluid = 4

  !> Floating bodies (docs/spec/bodies.md §bodies): body k owns the boundary
  !> particles of original indices first(k)..last(k) (a block of nbfm+1..nb,
  !> docs/spec/generator.md §layout). The spin om is anticlockwise-positive (x right, z up), the
  !> generator's convention; under i_compat = 1 the solver reads and writes the
  !> original's clockwise-positive value (its sign is flipped at the API).
  type, public :: sph_bodies
     integer :: n = 0
     integer, allocatable :: first(:), last(:)
     real(wp), allocatable :: mass(:), inertia(:), friction(:)   !< [kg/m], [kg m], mu
     real(wp), allocatable :: xc(:), zc(:), u(:), w(:), om(:), th(:)  !< centre, velocity, spin, angle
     real(wp), allocatable :: xc0(:), zc0(:), u0(:), w0(:), om0(:), th0(:)  !< at the start of the step
     real(wp), allocatable :: fx(:), fz(:), tq(:)      !< pair force and torque of the last reduction
     real(wp), allocatable :: fx0(:), fz0(:), tq0(:)   !< ... of the first evaluation of the step
     real(wp), allocatable :: nfx(:), nfz(:)           !< iBC = 1: non-friction force per contact particle
     !> iBC = 1, by original index, of the last evaluation: the bed-friction force of the particle's
     !> contacts on its body [N/m] and their count (docs/spec/bodies.md §bodies); not carried over steps
     real(wp), allocatable :: pfx(:), pfz(:)
     integer, allocatable :: pnc(:)
     integer, allocatable :: body(:)                   !< original index -> body (0: not floating)
     real(wp), allocatable :: ox(:), oz(:)             !< original index -> offset from the centre at th = 0
  end type sph_bodies

  !> Particle state. The per-particle arrays are indexed by *slot*: particles are
  !> kept in cell order (sph_divide reorders them in place when the neighbour
  !> list is rebuilt); `id(s)` is the particle's 1-based index in the original
  !> (SPHysics) order, `slot(id)` the inverse, `kind(s)` its class. Arrays of
  !> boundary data (bp_*, bn*, bdb_*, xb0, zb0) are indexed by id (1..nb).
  type, public :: sph_state
     integer :: np = 0
     integer :: nb = 0
     integer :: nbf = 0
     integer :: nbfm = 0
     integer :: nstart = 1        !< first particle integrated (1 for DBC, nb+1 otherwise)
     integer :: itime = 0         !< steps taken
     integer :: nlost = 0         !< fluid particles that left the domain so far
     real(wp) :: time = 0.0_wp
     real(wp) :: dt = 0.0_wp      !< the step to be taken next [s]
     real(wp) :: dt1 = 0.0_wp     !< force-based step of the last evaluation [s]
     real(wp) :: dt2 = 0.0_wp     !< Courant + viscous step of the last evaluation [s]
     real(wp) :: dt_new = 0.0_wp  !< CFL*min(dt1, dt2) [s]
     real(wp) :: visc_dt = 0.0_wp !< max r.v/(r2+eta2) of the last evaluation [1/s]
     real(wp) :: cs0 = 0.0_wp     !< reference speed of sound [m/s]
     real(wp) :: x_period = 0.0_wp !< period length of an X-periodic domain [m]
     real(wp) :: xmin_container = 0.0_wp
     real(wp) :: xmax_container = 0.0_wp
     real(wp) :: zmin_container = 0.0_wp
     ! Where and when the last error happened (set together with ierr).
     real(wp) :: err_time = 0.0_wp
     integer :: err_step = 0
     integer :: err_particle = 0
     ! Primary fields.
     real(wp), allocatable :: x(:), z(:), u(:), w(:)
     real(wp), allocatable :: rho(:), p(:), mass(:), cs(:), te(:)
     integer, allocatable :: iflag(:)   !< 1 active, 0 left the domain
     integer, allocatable :: id(:)      !< slot -> original 1-based index
     integer, allocatable :: kind(:)    !< slot -> kind_fixed .. kind_fluid
     integer, allocatable :: slot(:)    !< original index -> slot
     ! Rates of the last evaluation.
     real(wp), allocatable :: dudt(:), dwdt(:), drhodt(:), dtedt(:)
     real(wp), allocatable :: xcor(:), zcor(:)  !< XSPH velocity corrections (seed Eq. 7)
     ! Values at the start of the step (integrators).
     real(wp), allocatable :: xo(:), zo(:), uo(:), wo(:), rhoo(:), teo(:)
     ! Previous rates (Beeman) and previous values (Verlet).
     real(wp), allocatable :: dudt_m(:), dwdt_m(:), drhodt_m(:)
     real(wp), allocatable :: um(:), wm(:), rhom(:)
     ! SPS stress tau/rho^2 (seed Eq. 10), lagged by one evaluation, and the
     ! velocity gradient of the last evaluation (d u_a / d x_b).
     real(wp), allocatable :: sps_xx(:), sps_xz(:), sps_zz(:)
     real(wp), allocatable :: dudx(:), dudz(:), dwdx(:), dwdz(:)
     real(wp), allocatable :: vort(:)          !< vorticity dw/dx - du/dz (seed Eq. 14)
     ! Kernel gradient correction L = M^-1 per particle (KGC).
     real(wp), allocatable :: l11(:), l12(:), l21(:), l22(:)
     ! Repulsive boundary (iBC = 1): pointers to the neighbouring boundary
     ! particles (NORMALS.init), unit normals into the fluid and spacings.
     integer, allocatable :: bp_minus(:), bp_plus(:)
     real(wp), allocatable :: bnx(:), bnz(:), bdb_minus(:), bdb_plus(:)
     ! Initial positions of the boundary particles (prescribed motion).
     real(wp), allocatable :: xb0(:), zb0(:)
     ! Floating bodies (none unless set through the API).
     type(sph_bodies) :: fb
     ! Riemann-solver SPH (docs/spec/riemann.md §riemann). Conservative formulation:
     ! `mass` is the evolved mass M, `vol` the evolved volume V, dudt/dwdt hold the
     ! momentum rates dQ/dt = d(Mv)/dt (a force, gravity included) and dtedt the
     ! total-energy rate d(VE)/dt; e stays in `te`. mass_ini is the mass at t = 0.
     real(wp), allocatable :: vol(:), volo(:), dvoldt(:), masso(:), dmassdt(:), mass_ini(:)
     !> MUSCL gradients (x, z components of the 4 reconstructed variables) of the
     !> last evaluation, used by the next one (tvd_new: being summed).
     real(wp), allocatable :: tvd_g(:, :), tvd_new(:, :)
     !> Dynamic SPS (cfg%i_sps = 1): the clipped coefficient C of the last evaluation
     !> (nu_t = C dl^2 |S|; sph_sps_dynamic), zero for the static model.
     real(wp), allocatable :: sps_cdyn(:)
  end type sph_state

  !> Prescribed motion of the forced-moving boundary particles
  !> (docs/spec/motion.md §paddles, docs/spec/motion.md §gate).
  type, public :: sph_motion
     integer :: paddle_type = 0         !< 0 none, 1 piston, 2 piston-flap, 3 piston from a table
     integer :: paddle_first = 0, paddle_last = -1
     real(wp) :: paddle_swl = 0.0_wp     !< flap: still-water depth at the paddle [m]
     real(wp) :: flap_length = 0.0_wp    !< flap: pivot depth below the bed [m]
     real(wp) :: stroke = 0.0_wp         !< flap: full stroke at the SWL [m]
     integer :: nfreq = 0
     real(wp), allocatable :: amplitude(:), period(:), twinitial(:)
     real(wp), allocatable :: table_t(:), table_x(:), table_u(:)
     integer :: gate_first = 0, gate_last = -1
     real(wp) :: gate_vx = 0.0_wp, gate_vz = 0.0_wp, gate_t0 = 0.0_wp
     real(wp) :: gate_zmax = huge(1.0_wp)  !< gate particles stop rising at this z [m]
     ! Raichlen sliding wedge (docs/spec/motion.md §wedge): particles wedge_first..wedge_last
     ! slide down the slope tan(beta) = wedge_slope by X(t), the table (wedge_t, wedge_x [m]).
     integer :: wedge_first = 0, wedge_last = -1
     real(wp) :: wedge_slope = 0.0_wp
     real(wp), allocatable :: wedge_t(:), wedge_x(:)
  end type sph_motion
end module sph_types

!> Boundary treatments (docs/spec/numerics.md §dbc, docs/spec/numerics.md §repulsive).
!>
!> Dynamic boundary particles (iBC = 2; Dalrymple & Knio 2001, Crespo et al.
!> 2007): they take part in every pair term but are not moved by the
!> integrator; every ndt_DBCPerform-th step their density is integrated too
!> and clamped at rho0.
!>
!> Repulsive boundary (iBC = 1; Monaghan & Kos 1999, Rogers & Dalrymple
!> 2008): a single line of boundary particles with unit normals exerts a
!> force on approaching fluid particles; boundary particles do not enter
!> the continuity, pressure or XSPH sums.
module sph_boundary
  use sph_kinds, only: wp, pi
  use sph_types, only: sph_config, sph_state
  implicit none
  private

  integer, parameter, public :: bc_repulsive = 1
  integer, parameter, public :: bc_dynamic = 2

  public :: dbc_step_due, repulsive_force, update_normals

contains

  !> True when the step about to be taken (number itime+1) updates the
  !> densities of the dynamic boundary particles.
  pure logical function dbc_step_due(cfg, st)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(in) :: st
    dbc_step_due = (cfg%ibc == bc_dynamic) .and. (mod(st%itime + 1, max(cfg%ndt_dbc, 1)) == 0)
  end function dbc_step_due

  !> Repulsive wall force per unit mass on fluid particle i from boundary
  !> particle j (docs/spec/numerics.md §repulsive, SPHysics monaghanBC):
  !> f = n 1/2 (1 + cos(pi |xi| / db)) A (eps_z + eps_u) (1 - q) / sqrt(q),
  !> q = psi / 2h, psi = r_ij . n, xi = r_ij . t, t = (n_z, -n_x),
  !> A = 0.01 c_i^2 / (beta^2 h) (less c_i u_n / (beta h) when separating),
  !> beta = coef / 10, and A >= 0 (i_compat = 1: A may turn negative, an attraction, as in
  !> SPHysics). (drx, drz) = r_i - r_j, (dux, duz) = v_i - v_j.
  pure subroutine repulsive_force(cfg, cs0, h, drx, drz, dux, duz, ci, zi, nx, nz, dbm, dbp, zb, ub, wb, fx, fz)
    type(sph_config), intent(in) :: cfg
    real(wp), intent(in) :: cs0, h, drx, drz, dux, duz, ci, zi, nx, nz, dbm, dbp, zb, ub, wb
    real(wp), intent(out) :: fx, fz
    real(wp) :: psi, xi, db, q, un, beta, a, epsz, epsu, dyn, f

    fx = 0.0_wp; fz = 0.0_wp
    psi = drx * nx + drz * nz
    if (psi <= 0.0_wp) return
    q = psi / (2.0_wp * h)
    if (q >= 1.0_wp) return
    xi = drx * nz - drz * nx
    if (xi > 0.0_wp) then
       db = dbp
    else
       db = dbm
    end if
    if (abs(xi) >= db) return
    un = dux * nx + duz * nz
    beta = cfg%coef / 10.0_wp
    a = 0.01_wp * ci * ci / (beta * beta * h)
    if (un > 0.0_wp) a = a - ci * un / (beta * h)
    ! The separation term only weakens the repulsion (its damping): once u_n > 0.01 c_i / beta it
    ! would make A negative, and with the (1 - q)/sqrt(q) profile the wall then pulls a receding
    ! particle back with a force that diverges at psi -> 0 (SF2005's blow-up at t = 37.5 s: a
    ! -1.77e4 m/s^2 kick through the bed line, validation/long_run). A >= 0 here; the original's
    ! attraction under i_compat = 1.
    if (cfg%i_compat /= 1) a = max(a, 0.0_wp)
    ! Depth factor eps_z and velocity factor eps_u
    dyn = 0.0_wp                              ! |v_b|^2 / (2 g h_SWL); none without gravity
    if (cfg%g > 0.0_wp) dyn = (ub * ub + wb * wb) / (2.0_wp * cfg%g * cfg%h_swl)
    epsz = abs(1.0_wp - zb / cfg%h_swl)
    if (epsz > 0.98_wp) then
       epsz = 1.0_wp
    else if (zi > cfg%h_swl) then
       epsz = 0.02_wp + dyn
    else
       epsz = 0.02_wp + epsz + dyn
    end if
    epsu = 0.0_wp
    if (un < 0.0_wp) epsu = min(40.0_wp * abs(un) / cs0, 1.0_wp)
    f = 0.5_wp * (1.0_wp + cos(pi * abs(xi) / db)) * a * (epsz + epsu) * (1.0_wp - q) / sqrt(q)
    fx = f * nx
    fz = f * nz
  end subroutine repulsive_force

  !> Unit normals and neighbour spacings of boundary particles n1..n2
  !> (original indices) from their NORMALS.init pointers (SPHysics
  !> updateNormals): n = (-dz, dx)/|d| with d = (r_{i+1} - r_i) + (r_i - r_{i-1});
  !> an end point, whose pointer is itself, mirrors the other side. A pointer
  !> beyond the boundary particles (the original's last wedge particle points to
  !> particle nb + 1, a fluid particle; docs/spec/motion.md §wedge) counts as the particle itself, or,
  !> with `outside` true (i_compat = 1), is followed as SPHysics does.
  subroutine update_normals(st, n1, n2, outside)
    type(sph_state), intent(inout) :: st
    integer, intent(in) :: n1, n2
    logical, intent(in), optional :: outside
    integer :: j, jm, jp, sj, sm, sp, last
    real(wp) :: ddx, ddz, dm, dp, d
    last = st%nb
    if (present(outside)) then
       if (outside) last = st%np
    end if
    do j = n1, n2
       jm = st%bp_minus(j); jp = st%bp_plus(j)
       if (jm < 1 .or. jm > last) jm = j
       if (jp < 1 .or. jp > last) jp = j
       sj = st%slot(j); sm = st%slot(jm); sp = st%slot(jp)
       ddx = st%x(sp) - st%x(sm)
       ddz = st%z(sp) - st%z(sm)
       d = sqrt(ddx * ddx + ddz * ddz)
       if (d > 0.0_wp) then
          st%bnx(j) = -ddz / d
          st%bnz(j) = ddx / d
       else
          st%bnx(j) = 0.0_wp
          st%bnz(j) = 0.0_wp
       end if
       dm = sqrt((st%x(sj) - st%x(sm))**2 + (st%z(sj) - st%z(sm))**2)
       dp = sqrt((st%x(sp) - st%x(sj))**2 + (st%z(sp) - st%z(sj))**2)
       ! A neighbour on top of the particle (a body corner, where two faces each hold the corner
       ! point, docs/spec/generator.md §body-particles, linked into one chain) spans nothing:
       ! it counts as a chain end, whose spacing mirrors the other side
       ! (docs/spec/numerics.md §repulsive), as for a pointer to itself. Otherwise that side
       ! of the particle would exert no force at all (xi = 0 takes the minus side), which made
       ! the forces on a symmetric body asymmetric.
       if (jm == j .or. .not. dm > 0.0_wp) dm = dp
       if (jp == j .or. .not. dp > 0.0_wp) dp = dm
       st%bdb_minus(j) = dm
       st%bdb_plus(j) = dp
    end do
  end subroutine update_normals
end module sph_boundary

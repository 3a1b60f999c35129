!> Rigid-body motion of floating bodies (docs/spec/bodies.md §bodies; SPHysics
!> rigid_body_motion / movingObjects, implemented from the reference text).
!>
!> The pair loops (sph_ac, floating_sums) leave in dudt, dwdt of every floating
!> particle the pair force on it [N/m]. Here the forces of each body are summed
!> in a fixed order (its particles by original index, one body after the other),
!> so that the result does not depend on the thread count, gravity M g is added,
!> and the body is integrated with the scheme of the fluid:
!>
!> * predictor-corrector: U^{n+1/2} = U^n + dt/2 A^n, X^{n+1/2} = X^n + dt/2 U^n;
!>   then X^{n+1} = X^n + dt U^{n+1/2}, U^{n+1} = U^n + dt A^{n+1/2};
!> * symplectic: the same half step, then U^{n+1} = U^n + dt A^{n+1/2},
!>   X^{n+1} = X^n + dt/2 (U^n + U^{n+1});
!> * Verlet: X^{n+1} = X^n + dt U^n + dt^2/2 A^n, U^{n+1} = U^n + dt A^n;
!> * Beeman: predicted X = X^n + dt U^n + dt^2/2 A^n, U = U^n + dt A^n; corrected
!>   X^{n+1} = X^n + dt U^n + dt^2 (A^{n+1} + 2 A^n)/6, U^{n+1} = U^n + dt (A^n + A^{n+1})/2;
!>
!> and likewise the angle th and spin om (anticlockwise-positive) with the torque
!> tau = sum (x_i - X) F_z,i - (z_i - Z) F_x,i over I. The particles are then
!> placed rigidly, x_i = X + R(th) o_i with the offsets o_i of t = 0, and move with
!> u_i = U - om (z_i - Z), w_i = W + om (x_i - X).
!>
!> Under i_compat = 1 the original's update is reproduced instead: each call adds
!> two explicit-Euler half steps X += dt/2 U_old, U += dt/2 F/M, om += dt/2 tau/I,
!> x_i += dt/2 v_i (the particle's previous velocity), v_i from the new U, om and
!> arm; no update in the first step of a run; twice per step for the
!> predictor-corrector and symplectic schemes, once (still by dt/2) at the end of a
!> Beeman step, never under Verlet (the original's dt2 is never set there).
module sph_floating
  use sph_kinds, only: wp
  use sph_types, only: sph_config, sph_state
  use sph_boundary, only: bc_repulsive, update_normals
  implicit none
  private

  integer, parameter, public :: stage_predictor = 0  !< after the first evaluation of a step
  integer, parameter, public :: stage_final = 1      !< after the last evaluation of a step

  public :: bodies_allocate, bodies_initialise, bodies_set_angles, move_bodies, reduce_forces

contains

  !> Allocate the state of n bodies for a run of nb boundary particles.
  subroutine bodies_allocate(st, n)
    type(sph_state), intent(inout) :: st
    integer, intent(in) :: n
    associate (fb => st%fb)
      fb%n = n
      if (allocated(fb%first)) deallocate (fb%first, fb%last, fb%mass, fb%inertia, fb%friction, fb%xc, &
           fb%zc, fb%u, fb%w, fb%om, fb%th, fb%xc0, fb%zc0, fb%u0, fb%w0, fb%om0, fb%th0, fb%fx, fb%fz, &
           fb%tq, fb%fx0, fb%fz0, fb%tq0, fb%nfx, fb%nfz, fb%body, fb%ox, fb%oz, fb%pfx, fb%pfz, fb%pnc)
      allocate (fb%first(n), fb%last(n), source=0)
      allocate (fb%mass(n), fb%inertia(n), fb%friction(n), fb%xc(n), fb%zc(n), fb%u(n), fb%w(n), &
           fb%om(n), fb%th(n), fb%xc0(n), fb%zc0(n), fb%u0(n), fb%w0(n), fb%om0(n), fb%th0(n), &
           fb%fx(n), fb%fz(n), fb%tq(n), fb%fx0(n), fb%fz0(n), fb%tq0(n), fb%nfx(n), fb%nfz(n), source=0.0_wp)
      allocate (fb%body(max(st%nb, 1)), source=0)
      allocate (fb%ox(max(st%nb, 1)), fb%oz(max(st%nb, 1)), source=0.0_wp)
      allocate (fb%pfx(max(st%nb, 1)), fb%pfz(max(st%nb, 1)), source=0.0_wp)
      allocate (fb%pnc(max(st%nb, 1)), source=0)
    end associate
  end subroutine bodies_allocate

  !> Complete the body state once the bodies' data are set: the particle -> body
  !> map, the offsets of the particles from their centre (minimum image in an
  !> X-periodic domain) and, except under i_compat = 1 (where the particles keep
  !> their IPART velocities until the first update, as in the original), the rigid
  !> particle velocities of the initial U, W, om.
  subroutine bodies_initialise(cfg, st)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    integer :: k, id, s
    associate (fb => st%fb)
      fb%body = 0
      fb%th = 0.0_wp
      do k = 1, fb%n
         do id = fb%first(k), fb%last(k)
            s = st%slot(id)
            fb%body(id) = k
            fb%ox(id) = arm_x(st, st%x(s) - fb%xc(k))
            fb%oz(id) = st%z(s) - fb%zc(k)
            if (cfg%i_compat /= 1) then
               st%u(s) = fb%u(k) - fb%om(k) * fb%oz(id)
               st%w(s) = fb%w(k) + fb%om(k) * fb%ox(id)
            end if
         end do
      end do
      fb%fx = 0.0_wp; fb%fz = 0.0_wp; fb%tq = 0.0_wp
      fb%nfx = 0.0_wp; fb%nfz = 0.0_wp
    end associate
  end subroutine bodies_initialise

  !> A restart at body angles th (docs/spec/bodies.md §body-restart): the bodies have
  !> turned through th(k) since t = 0, so the offsets of the particles in the body
  !> frame are o_i = R(-th) (x_i - X) of their current arms (after `bodies_initialise`).
  subroutine bodies_set_angles(st, th)
    type(sph_state), intent(inout) :: st
    real(wp), intent(in) :: th(:)
    integer :: k, id
    real(wp) :: c, sn, ax, az
    associate (fb => st%fb)
      do k = 1, fb%n
         fb%th(k) = th(k)
         c = cos(th(k)); sn = sin(th(k))
         do id = fb%first(k), fb%last(k)
            ax = fb%ox(id); az = fb%oz(id)
            fb%ox(id) = c * ax + sn * az
            fb%oz(id) = -sn * ax + c * az
         end do
      end do
    end associate
  end subroutine bodies_set_angles

  !> Minimum image of an x separation in an X-periodic domain (docs/spec/bodies.md §body-update).
  pure real(wp) function arm_x(st, ax) result(a)
    type(sph_state), intent(in) :: st
    real(wp), intent(in) :: ax
    a = ax
    if (st%x_period > 0.0_wp) then
       if (a > 0.5_wp * st%x_period) a = a - st%x_period
       if (a < -0.5_wp * st%x_period) a = a + st%x_period
    end if
  end function arm_x

  !> x wrapped into the period of an X-periodic domain.
  pure real(wp) function wrap(st, x) result(xw)
    type(sph_state), intent(in) :: st
    real(wp), intent(in) :: x
    xw = x
    if (st%x_period > 0.0_wp) xw = st%xmin_container + modulo(x - st%xmin_container, st%x_period)
  end function wrap

  !> Sum the pair forces (dudt, dwdt of the floating particles) of each body and
  !> their anticlockwise torque about its current centre, in a fixed order (the
  !> body's particles by original index): deterministic for any thread count.
  subroutine reduce_forces(st)
    type(sph_state), intent(inout) :: st
    integer :: k, id, s
    real(wp) :: fx, fz, tq, ax, az
    associate (fb => st%fb)
      do k = 1, fb%n
         fx = 0.0_wp; fz = 0.0_wp; tq = 0.0_wp
         do id = fb%first(k), fb%last(k)
            s = st%slot(id)
            ax = arm_x(st, st%x(s) - fb%xc(k))
            az = st%z(s) - fb%zc(k)
            fx = fx + st%dudt(s)
            fz = fz + st%dwdt(s)
            tq = tq + ax * st%dwdt(s) - az * st%dudt(s)
         end do
         fb%fx(k) = fx; fb%fz(k) = fz; fb%tq(k) = tq
      end do
    end associate
  end subroutine reduce_forces

  !> Move the bodies after an evaluation: `stage` is stage_predictor after the
  !> first evaluation of a step (rates at t^n) and stage_final after the last one;
  !> dt is the step being taken.
  subroutine move_bodies(cfg, st, stage, dt)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    integer, intent(in) :: stage
    real(wp), intent(in) :: dt
    if (st%fb%n == 0) return
    call reduce_forces(st)
    if (cfg%i_compat == 1) then
       ! The original (docs/spec/bodies.md §body-update): not in the first step of a run;
       ! PC and symplectic after both evaluations, Beeman at the end only, Verlet never.
       if (st%itime == 0) return
       select case (cfg%i_algorithm)
       case (2)
          return
       case (4)
          if (stage /= stage_final) return
       end select
       call contact_normal_force(cfg, st)
       call compat_update(cfg, st, 0.5_wp * dt)
    else
       if (cfg%ibc == bc_repulsive) call contact_normal_force(cfg, st)
       call rigid_update(cfg, st, stage, dt)
       call place_rigid(st)
    end if
    if (cfg%ibc == bc_repulsive) call update_normals(st, st%nbfm + 1, st%nb)
  end subroutine move_bodies

  !> iBC = 1 bed friction (docs/spec/bodies.md §friction): the body's
  !> "non-friction force per contact particle" N = (F - F_fric)/n_c from this
  !> evaluation's contacts (F = pair forces + M g, F_fric the friction of the contacts,
  !> summed per body in a fixed order), or N = F - F_fric without contacts, where the
  !> original counts gravity twice (N = F + M g - F_fric; i_compat = 1). The next
  !> evaluation caps the static friction of each contact at |N.t|.
  subroutine contact_normal_force(cfg, st)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    integer :: k, id, nc
    real(wp) :: frx, frz, gz
    associate (fb => st%fb)
      do k = 1, fb%n
         frx = 0.0_wp; frz = 0.0_wp; nc = 0
         do id = fb%first(k), fb%last(k)
            frx = frx + fb%pfx(id)
            frz = frz + fb%pfz(id)
            nc = nc + fb%pnc(id)
         end do
         gz = -fb%mass(k) * cfg%g
         if (nc > 0) then
            fb%nfx(k) = (fb%fx(k) - frx) / real(nc, wp)
            fb%nfz(k) = (fb%fz(k) + gz - frz) / real(nc, wp)
         else
            fb%nfx(k) = fb%fx(k) - frx
            fb%nfz(k) = fb%fz(k) + gz - frz
            if (cfg%i_compat == 1) fb%nfz(k) = fb%nfz(k) + gz
         end if
      end do
    end associate
  end subroutine contact_normal_force

  !> sphdrive's body integration (module header), with gravity -g in z.
  subroutine rigid_update(cfg, st, stage, dt)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    integer, intent(in) :: stage
    real(wp), intent(in) :: dt
    integer :: k
    real(wp) :: ax, az, al, ax0, az0, al0, half, uh, wh, omh
    half = 0.5_wp * dt
    associate (fb => st%fb)
      do k = 1, fb%n
         ax = fb%fx(k) / fb%mass(k)
         az = fb%fz(k) / fb%mass(k) - cfg%g
         al = fb%tq(k) / fb%inertia(k)
         if (stage == stage_predictor) then
            fb%xc0(k) = fb%xc(k); fb%zc0(k) = fb%zc(k); fb%th0(k) = fb%th(k)
            fb%u0(k) = fb%u(k); fb%w0(k) = fb%w(k); fb%om0(k) = fb%om(k)
            fb%fx0(k) = fb%fx(k); fb%fz0(k) = fb%fz(k); fb%tq0(k) = fb%tq(k)
            select case (cfg%i_algorithm)
            case (2, 4)     ! Verlet (final), Beeman (predicted)
               fb%xc(k) = fb%xc0(k) + dt * fb%u0(k) + half * dt * ax
               fb%zc(k) = fb%zc0(k) + dt * fb%w0(k) + half * dt * az
               fb%th(k) = fb%th0(k) + dt * fb%om0(k) + half * dt * al
               fb%u(k) = fb%u0(k) + dt * ax
               fb%w(k) = fb%w0(k) + dt * az
               fb%om(k) = fb%om0(k) + dt * al
            case default    ! predictor-corrector and symplectic: to t^n + dt/2
               fb%xc(k) = fb%xc0(k) + half * fb%u0(k)
               fb%zc(k) = fb%zc0(k) + half * fb%w0(k)
               fb%th(k) = fb%th0(k) + half * fb%om0(k)
               fb%u(k) = fb%u0(k) + half * ax
               fb%w(k) = fb%w0(k) + half * az
               fb%om(k) = fb%om0(k) + half * al
            end select
         else
            select case (cfg%i_algorithm)
            case (2)
               cycle
            case (3)        ! symplectic
               fb%u(k) = fb%u0(k) + dt * ax
               fb%w(k) = fb%w0(k) + dt * az
               fb%om(k) = fb%om0(k) + dt * al
               fb%xc(k) = fb%xc0(k) + half * (fb%u0(k) + fb%u(k))
               fb%zc(k) = fb%zc0(k) + half * (fb%w0(k) + fb%w(k))
               fb%th(k) = fb%th0(k) + half * (fb%om0(k) + fb%om(k))
            case (4)        ! Beeman corrector
               ax0 = fb%fx0(k) / fb%mass(k)
               az0 = fb%fz0(k) / fb%mass(k) - cfg%g
               al0 = fb%tq0(k) / fb%inertia(k)
               fb%xc(k) = fb%xc0(k) + dt * fb%u0(k) + dt * dt * (ax + 2.0_wp * ax0) / 6.0_wp
               fb%zc(k) = fb%zc0(k) + dt * fb%w0(k) + dt * dt * (az + 2.0_wp * az0) / 6.0_wp
               fb%th(k) = fb%th0(k) + dt * fb%om0(k) + dt * dt * (al + 2.0_wp * al0) / 6.0_wp
               fb%u(k) = fb%u0(k) + half * (ax0 + ax)
               fb%w(k) = fb%w0(k) + half * (az0 + az)
               fb%om(k) = fb%om0(k) + half * (al0 + al)
            case default    ! predictor-corrector: phi^{n+1} = phi^n + dt dphi/dt(t^{n+1/2})
               uh = fb%u(k); wh = fb%w(k); omh = fb%om(k)
               fb%u(k) = fb%u0(k) + dt * ax
               fb%w(k) = fb%w0(k) + dt * az
               fb%om(k) = fb%om0(k) + dt * al
               fb%xc(k) = fb%xc0(k) + dt * uh
               fb%zc(k) = fb%zc0(k) + dt * wh
               fb%th(k) = fb%th0(k) + dt * omh
            end select
         end if
         fb%xc(k) = wrap(st, fb%xc(k))
      end do
    end associate
  end subroutine rigid_update

  !> Place every floating particle rigidly: x = X + R(th) o, v = U + om e_y x (x - X).
  subroutine place_rigid(st)
    type(sph_state), intent(inout) :: st
    integer :: k, id, s
    real(wp) :: c, sn, ax, az
    associate (fb => st%fb)
      do k = 1, fb%n
         c = cos(fb%th(k)); sn = sin(fb%th(k))
         do id = fb%first(k), fb%last(k)
            s = st%slot(id)
            ax = c * fb%ox(id) - sn * fb%oz(id)
            az = sn * fb%ox(id) + c * fb%oz(id)
            st%x(s) = wrap(st, fb%xc(k) + ax)
            st%z(s) = fb%zc(k) + az
            st%u(s) = fb%u(k) - fb%om(k) * az
            st%w(s) = fb%w(k) + fb%om(k) * ax
         end do
      end do
    end associate
  end subroutine place_rigid

  !> The original's update by hdt = dt/2 (docs/spec/bodies.md §body-update), in the
  !> anticlockwise sign of this module (the original's Omega is -om).
  subroutine compat_update(cfg, st, hdt)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    real(wp), intent(in) :: hdt
    integer :: k, id, s
    real(wp) :: uo, wo, omo, ax, az
    associate (fb => st%fb)
      do k = 1, fb%n
         uo = fb%u(k); wo = fb%w(k); omo = fb%om(k)
         fb%xc(k) = wrap(st, fb%xc(k) + hdt * uo)
         fb%zc(k) = fb%zc(k) + hdt * wo
         fb%th(k) = fb%th(k) + hdt * omo            ! not in the original: a diagnostic
         fb%u(k) = uo + hdt * fb%fx(k) / fb%mass(k)
         fb%w(k) = wo + hdt * (fb%fz(k) / fb%mass(k) - cfg%g)
         fb%om(k) = omo + hdt * fb%tq(k) / fb%inertia(k)
         do id = fb%first(k), fb%last(k)
            s = st%slot(id)
            st%x(s) = wrap(st, st%x(s) + hdt * st%u(s))
            st%z(s) = st%z(s) + hdt * st%w(s)
            ax = arm_x(st, st%x(s) - fb%xc(k))
            az = st%z(s) - fb%zc(k)
            st%u(s) = fb%u(k) - fb%om(k) * az
            st%w(s) = fb%w(k) + fb%om(k) * ax
         end do
      end do
    end associate
  end subroutine compat_update
end module sph_floating

!> The conservative Riemann-SPH time steps (docs/spec/riemann.md §riemann):
!> predictor-corrector and symplectic on the conserved variables V, M, Q = Mv
!> and VE, chosen by sph_step::time_step for i_riemann = 1.
module sph_step_riemann
  use sph_kinds, only: wp, err_ok
  use sph_types, only: sph_config, sph_state, sph_motion, kind_fluid
  use sph_evaluate, only: sph_work, evaluate, place_boundaries, finish_step
  use sph_eos, only: eos_point
  use sph_floating, only: move_bodies, stage_predictor, stage_final
  implicit none
  private

  public :: step_pc_conservative, step_symplectic_conservative

contains


  !> Conservative Riemann SPH (docs/spec/riemann.md §riemann): the derived fields
  !> of particle i from its conserved variables: rho = M/V, v = Q/M,
  !> e = (VE)/M - |v|^2/2, then p and cs.
  pure subroutine derive_conservative(cfg, st, i, qx, qz, en)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    integer, intent(in) :: i
    real(wp), intent(in) :: qx, qz, en
    st%rho(i) = st%mass(i) / st%vol(i)
    st%u(i) = qx / st%mass(i)
    st%w(i) = qz / st%mass(i)
    st%te(i) = en / st%mass(i) - 0.5_wp * (st%u(i)**2 + st%w(i)**2)
    call eos_point(cfg%i_eos, st%rho(i), st%te(i), cfg%b_tait, cfg%rho0, cfg%gamma, st%cs0, st%p(i), st%cs(i))
  end subroutine derive_conservative

  !> The first half of the conservative predictor-corrector and symplectic
  !> steps (docs/spec/riemann.md §riemann): evaluate at t^n, save the state and move V, M, Q = Mv,
  !> VE = M (e + |v|^2/2) and x (with XSPH) of the fluid to t^n + dt/2.
  subroutine half_step_conservative(cfg, st, mo, wk, ddt_p, ierr, errmsg)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(sph_motion), intent(in) :: mo
    type(sph_work), intent(inout) :: wk
    real(wp), intent(out) :: ddt_p
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    integer :: i
    real(wp) :: half, qx, qz, en

    half = 0.5_wp * st%dt
    ddt_p = st%dt
    call evaluate(cfg, st, wk, .true., ierr, errmsg)
    if (ierr /= err_ok) return
    ddt_p = st%dt_new
    !$omp parallel do schedule(static) private(qx, qz, en)
    do i = 1, st%np
       st%xo(i) = st%x(i); st%zo(i) = st%z(i); st%uo(i) = st%u(i); st%wo(i) = st%w(i)
       st%rhoo(i) = st%rho(i); st%teo(i) = st%te(i); st%volo(i) = st%vol(i); st%masso(i) = st%mass(i)
       if (st%iflag(i) == 0 .or. st%kind(i) /= kind_fluid) cycle
       qx = st%masso(i) * st%uo(i) + half * st%dudt(i)
       qz = st%masso(i) * st%wo(i) + half * st%dwdt(i)
       en = st%masso(i) * (st%teo(i) + 0.5_wp * (st%uo(i)**2 + st%wo(i)**2)) + half * st%dtedt(i)
       st%vol(i) = st%volo(i) + half * st%dvoldt(i)
       st%mass(i) = st%masso(i) + half * st%dmassdt(i)
       st%x(i) = st%xo(i) + half * (st%uo(i) + st%xcor(i))
       st%z(i) = st%zo(i) + half * (st%wo(i) + st%zcor(i))
       call derive_conservative(cfg, st, i, qx, qz, en)
    end do
    !$omp end parallel do
    call place_boundaries(cfg, st, mo, st%time + half)
    call move_bodies(cfg, st, stage_predictor, st%dt)   ! forces of the first evaluation (docs/spec/bodies.md §bodies)
  end subroutine half_step_conservative

  !> Conservative predictor-corrector (docs/spec/riemann.md §riemann): phi^{n+1} = 2 phi^{n+1/2} - phi^n
  !> for V, M, Q, VE and x (with XSPH), phi^{n+1/2} from the rates at the half step.
  subroutine step_pc_conservative(cfg, st, mo, wk, ierr, errmsg)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(sph_motion), intent(in) :: mo
    type(sph_work), intent(inout) :: wk
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    integer :: i
    real(wp) :: dt, half, ddt_p, qx, qz, en, qxo, qzo, eno

    dt = st%dt
    half = 0.5_wp * dt
    call half_step_conservative(cfg, st, mo, wk, ddt_p, ierr, errmsg)
    if (ierr /= err_ok) return
    call evaluate(cfg, st, wk, .false., ierr, errmsg)
    if (ierr /= err_ok) return
    !$omp parallel do schedule(static) private(qx, qz, en, qxo, qzo, eno)
    do i = 1, st%np
       if (st%iflag(i) == 0 .or. st%kind(i) /= kind_fluid) cycle
       qxo = st%masso(i) * st%uo(i)
       qzo = st%masso(i) * st%wo(i)
       eno = st%masso(i) * (st%teo(i) + 0.5_wp * (st%uo(i)**2 + st%wo(i)**2))
       qx = 2.0_wp * (qxo + half * st%dudt(i)) - qxo
       qz = 2.0_wp * (qzo + half * st%dwdt(i)) - qzo
       en = 2.0_wp * (eno + half * st%dtedt(i)) - eno
       st%vol(i) = 2.0_wp * (st%volo(i) + half * st%dvoldt(i)) - st%volo(i)
       st%mass(i) = 2.0_wp * (st%masso(i) + half * st%dmassdt(i)) - st%masso(i)
       st%x(i) = 2.0_wp * (st%xo(i) + half * (st%u(i) + st%xcor(i))) - st%xo(i)
       st%z(i) = 2.0_wp * (st%zo(i) + half * (st%w(i) + st%zcor(i))) - st%zo(i)
       call derive_conservative(cfg, st, i, qx, qz, en)
    end do
    !$omp end parallel do
    call place_boundaries(cfg, st, mo, st%time + dt)
    call move_bodies(cfg, st, stage_final, dt)
    call finish_step(cfg, st, dt, min(ddt_p, st%dt_new))
  end subroutine step_pc_conservative

  !> Conservative symplectic step (docs/spec/riemann.md §riemann): after the half step,
  !> V = V^n (2 + eps_V dt)/(2 - eps_V dt) with eps_V = (dV/dt)/V at the half step,
  !> M = M^n (2 M' + dt dM/dt)/(2 M' - dt dM/dt) (M' at the half step),
  !> Q = Q^n + dt dQ/dt, x = x^n + dt/2 (v^n + v^{n+1}) (no XSPH), VE = (VE)' + dt/2 d(VE)/dt.
  subroutine step_symplectic_conservative(cfg, st, mo, wk, ierr, errmsg)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    type(sph_motion), intent(in) :: mo
    type(sph_work), intent(inout) :: wk
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    integer :: i
    real(wp) :: dt, half, ddt_p, qx, qz, en, epsv, mh

    dt = st%dt
    half = 0.5_wp * dt
    call half_step_conservative(cfg, st, mo, wk, ddt_p, ierr, errmsg)
    if (ierr /= err_ok) return
    call evaluate(cfg, st, wk, .false., ierr, errmsg)
    if (ierr /= err_ok) return
    !$omp parallel do schedule(static) private(qx, qz, en, epsv, mh)
    do i = 1, st%np
       if (st%iflag(i) == 0 .or. st%kind(i) /= kind_fluid) cycle
       mh = st%mass(i)
       en = mh * (st%te(i) + 0.5_wp * (st%u(i)**2 + st%w(i)**2)) + half * st%dtedt(i)
       epsv = st%dvoldt(i) / st%vol(i)
       st%vol(i) = st%volo(i) * (2.0_wp + epsv * dt) / (2.0_wp - epsv * dt)
       st%mass(i) = st%masso(i) * (2.0_wp * mh + st%dmassdt(i) * dt) / (2.0_wp * mh - st%dmassdt(i) * dt)
       qx = st%masso(i) * st%uo(i) + dt * st%dudt(i)
       qz = st%masso(i) * st%wo(i) + dt * st%dwdt(i)
       st%x(i) = st%xo(i) + half * (st%uo(i) + qx / st%mass(i))
       st%z(i) = st%zo(i) + half * (st%wo(i) + qz / st%mass(i))
       call derive_conservative(cfg, st, i, qx, qz, en)
    end do
    !$omp end parallel do
    call place_boundaries(cfg, st, mo, st%time + dt)
    call move_bodies(cfg, st, stage_final, dt)
    call finish_step(cfg, st, dt, min(ddt_p, st%dt_new))
  end subroutine step_symplectic_conservative
end module sph_step_riemann

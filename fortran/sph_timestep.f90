!> Variable time step (SPHysics variable_time_step; docs/spec/numerics.md §timestep).
module sph_timestep
  use sph_kinds, only: wp
  use sph_types, only: sph_config, sph_state
  implicit none
  private
  public :: variable_time_step

contains

  !> dt1 = sqrt(h/|a + g|) for the particle with the largest pair force
  !> (of equal ones the first in the original order), dt2 = h/(cs_max + h
  !> visc_dt), dt_new = CFL min(dt1, dt2). csmax and imax (the original index
  !> of that fluid particle; huge if there is none) are reductions of the rates
  !> evaluation (sph_ac), whose dw/dt already includes gravity. For the
  !> conservative Riemann formulation the particle is the one with the largest
  !> pair force |dQ/dt - M g| and dt1 = sqrt(h/(|dQ/dt|/M)).
  !> Floating-body particles compete too (docs/spec/numerics.md §timestep, as
  !> SPHysics does): their pair force F (dudt, dwdt hold forces, sph_ac_floating)
  !> enters as F/m (as |F| for the conservative formulation, which compares
  !> forces), with gravity m g added for the chosen one, and their speeds enter
  !> cs_max (`floating_candidate`).
  subroutine variable_time_step(cfg, st, csmax, imax)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    real(wp), intent(in) :: csmax
    integer, intent(in) :: imax
    integer :: s, sb
    real(wp) :: amag, best, cmax, fx, fz
    logical :: cons

    cons = (cfg%i_riemann == 1)
    best = -1.0_wp
    if (imax < huge(1)) then
       s = st%slot(imax)
       ! the fluid candidate's pair force without gravity (the measure it was chosen by)
       fz = st%dwdt(s) + cfg%g
       if (cons) fz = st%dwdt(s) + cfg%g * st%mass(s)
       best = st%dudt(s)**2 + fz**2
    end if
    cmax = csmax
    call floating_candidate(cfg, st, best, sb, cmax)
    if (sb > 0) then
       ! F/m of the body particle; gravity is added for the chosen one, as for a fluid
       ! particle, except in the conservative formulation, where the original takes the
       ! stored rates as they are (measured: Case6's DT dt1 to 1e-5 only so)
       fx = st%dudt(sb) / st%mass(sb)
       fz = st%dwdt(sb) / st%mass(sb)
       if (.not. cons) fz = fz - cfg%g
       amag = sqrt(fx * fx + fz * fz)
    else if (imax < huge(1)) then
       amag = sqrt(st%dudt(s)**2 + st%dwdt(s)**2)
       ! Conservative Riemann SPH: the rates are forces dQ/dt (docs/spec/riemann.md §riemann): |F_k|/M_k
       if (cons) amag = amag / st%mass(s)
    else
       amag = cfg%g
    end if
    if (amag > 0.0_wp) then
       st%dt1 = sqrt(cfg%h / amag)
    else
       st%dt1 = huge(1.0_wp)
    end if
    st%dt2 = cfg%h / (cmax + cfg%h * st%visc_dt)
    st%dt_new = cfg%cfl * min(st%dt1, st%dt2)
  end subroutine variable_time_step

  !> The floating-body particles in the force criterion of dt1 and in cs_max
  !> (SPHysics variable_time_step, docs/spec/numerics.md §timestep): sb is the slot of
  !> the body particle whose pair force measure |F|^2/m^2 (|F|^2 for the conservative
  !> formulation) exceeds `best`, the fluid candidate's, the largest of them (the first
  !> in the original order of equal ones; 0 when none does); cmax becomes the larger of
  !> itself and the particles' speeds. In a fixed order: thread-count independent.
  !> Why by default: only body particles feel the body-wall and body-body contact
  !> forces, so without them no time-step criterion sees a body striking a wall.
  subroutine floating_candidate(cfg, st, best, sb, cmax)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(in) :: st
    real(wp), intent(inout) :: best, cmax
    integer, intent(out) :: sb
    integer :: k, id, s
    real(wp) :: f2
    sb = 0
    if (st%fb%n == 0) return
    do k = 1, st%fb%n
       do id = st%fb%first(k), st%fb%last(k)
          s = st%slot(id)
          f2 = st%dudt(s)**2 + st%dwdt(s)**2
          if (cfg%i_riemann /= 1) f2 = f2 / st%mass(s)**2
          if (f2 > best) then
             best = f2
             sb = s
          end if
          cmax = max(cmax, sqrt(st%u(s)**2 + st%w(s)**2))
       end do
    end do
  end subroutine floating_candidate
end module sph_timestep

!> Energy sums (SPHysics energy; docs/spec/formats.md §ENERGY).
module sph_energy
  use sph_kinds, only: wp
  use sph_types, only: sph_config, sph_state, kind_fluid
  implicit none
  private
  public :: energy_sums

contains

  !> e = [time, Ek_fluid, Ep_fluid, TE_fluid, Ek_bound, Ep_bound, TE_bound]:
  !> kinetic sum(m|v|^2/2), potential sum(g m z), thermal sum(m e). Fluid:
  !> active only; boundaries: those integrated (all under DBC, none for iBC = 1).
  !> Summed serially in slot order (the same for every thread count).
  subroutine energy_sums(cfg, st, e)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(in) :: st
    real(wp), intent(out) :: e(7)
    integer :: i, o
    real(wp) :: m
    logical :: compat_mass
    ! Conservative Riemann SPH: the evolved mass M; SPHysics (i_compat = 1) sums the
    ! initial masses (docs/spec/riemann.md §riemann, "ENERGY still uses the initial m").
    compat_mass = (cfg%i_riemann == 1 .and. cfg%i_compat == 1 .and. size(st%mass_ini) == st%np)
    e = 0.0_wp
    e(1) = st%time
    do i = 1, st%np
       if (st%kind(i) == kind_fluid) then
          if (st%iflag(i) == 0) cycle
          o = 1
       else
          if (st%id(i) < st%nstart) cycle
          o = 4
       end if
       m = st%mass(i)
       if (compat_mass) m = st%mass_ini(i)
       e(o + 1) = e(o + 1) + 0.5_wp * m * (st%u(i)**2 + st%w(i)**2)
       e(o + 2) = e(o + 2) + cfg%g * m * st%z(i)
       e(o + 3) = e(o + 3) + m * st%te(i)
    end do
  end subroutine energy_sums
end module sph_energy

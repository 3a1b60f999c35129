!> Energy sums (SPHysics energy; sphysics_reference.md §5.3).
module sph_energy
  use sph_kinds, only: wp
  use sph_types, only: sph_config, sph_state
  implicit none
  private
  public :: energy_sums

contains

  !> e = [time, Ek_fluid, Ep_fluid, TE_fluid, Ek_bound, Ep_bound, TE_bound]:
  !> kinetic sum(m|v|^2/2), potential sum(g m z), thermal sum(m e). Fluid over
  !> nb+1..np (active only), boundaries over nstart..nb (zero for iBC = 1).
  subroutine energy_sums(cfg, st, e)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(in) :: st
    real(wp), intent(out) :: e(7)
    integer :: i
    e = 0.0_wp
    e(1) = st%time
    do i = st%nb + 1, st%np
       if (st%iflag(i) == 0) cycle
       e(2) = e(2) + 0.5_wp * st%mass(i) * (st%u(i)**2 + st%w(i)**2)
       e(3) = e(3) + cfg%g * st%mass(i) * st%z(i)
       e(4) = e(4) + st%mass(i) * st%te(i)
    end do
    do i = st%nstart, st%nb
       e(5) = e(5) + 0.5_wp * st%mass(i) * (st%u(i)**2 + st%w(i)**2)
       e(6) = e(6) + cfg%g * st%mass(i) * st%z(i)
       e(7) = e(7) + st%mass(i) * st%te(i)
    end do
  end subroutine energy_sums
end module sph_energy

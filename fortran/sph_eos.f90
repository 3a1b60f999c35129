!> Equations of state (sphysics_reference.md §2.3).
module sph_eos
  use sph_kinds, only: wp
  use sph_types, only: sph_config
  implicit none
  private

  integer, parameter, public :: eos_tait = 1

  public :: eos_is_supported, eos_cs0, eos_pressure, eos_density_from_pressure, eos_update

contains

  pure logical function eos_is_supported(i_eos)
    integer, intent(in) :: i_eos
    eos_is_supported = (i_eos == eos_tait)
  end function eos_is_supported

  !> Reference speed of sound c0 = sqrt(gamma B / rho0) (Tait).
  pure real(wp) function eos_cs0(cfg)
    type(sph_config), intent(in) :: cfg
    eos_cs0 = sqrt(cfg%gamma * cfg%b_tait / cfg%rho0)
  end function eos_cs0

  !> Tait equation, seed Eq. 8: p = B((rho/rho0)^gamma - 1), and
  !> cs = c0 (rho/rho0)^3 (SPHysics' exponent, exact for gamma = 7).
  elemental subroutine eos_pressure(rho, b, rho0, igamma, cs0, p, cs)
    real(wp), intent(in) :: rho, b, rho0, cs0
    integer, intent(in) :: igamma
    real(wp), intent(out) :: p, cs
    real(wp) :: ratio
    ratio = rho / rho0
    p = b * (ratio**igamma - 1.0_wp)
    cs = cs0 * ratio**3
  end subroutine eos_pressure

  !> Inverse of the Tait equation: rho = rho0 (1 + p/B)^(1/gamma).
  elemental real(wp) function eos_density_from_pressure(p, b, rho0, gamma) result(rho)
    real(wp), intent(in) :: p, b, rho0, gamma
    rho = rho0 * (1.0_wp + p / b)**(1.0_wp / gamma)
  end function eos_density_from_pressure

  !> p and cs of particles n1..n2 from their density.
  subroutine eos_update(cfg, cs0, n1, n2, rho, p, cs)
    type(sph_config), intent(in) :: cfg
    real(wp), intent(in) :: cs0
    integer, intent(in) :: n1, n2
    real(wp), intent(in) :: rho(:)
    real(wp), intent(inout) :: p(:), cs(:)
    integer :: i, igamma
    igamma = nint(cfg%gamma)
    !$omp parallel do schedule(static)
    do i = n1, n2
       call eos_pressure(rho(i), cfg%b_tait, cfg%rho0, igamma, cs0, p(i), cs(i))
    end do
    !$omp end parallel do
  end subroutine eos_update
end module sph_eos

!> Equations of state (docs/spec/numerics.md §eos), chosen by i_EoS.
module sph_eos
  use sph_kinds, only: wp
  use sph_types, only: sph_config, sph_state
  implicit none
  private

  integer, parameter, public :: eos_tait = 1
  integer, parameter, public :: eos_ideal_gas = 2
  integer, parameter, public :: eos_morris = 3

  public :: eos_is_supported, eos_cs0, eos_pressure, eos_density_from_pressure, eos_update, eos_point

contains

  pure logical function eos_is_supported(i_eos)
    integer, intent(in) :: i_eos
    eos_is_supported = any(i_eos == [eos_tait, eos_ideal_gas, eos_morris])
  end function eos_is_supported

  !> Reference speed of sound c0 = sqrt(gamma B / rho0) = coef sqrt(g h_SWL).
  !> (SPHysics sets c0 only for Tait; sphdrive uses it for Morris too.)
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
    p = b * (ipow(ratio, igamma) - 1.0_wp)
    cs = cs0 * ratio**3
  end subroutine eos_pressure

  !> x**n for an integer n >= 0 by binary powering, the very multiplications (and their
  !> order) of libgcc's __powidf2 that `x**n` calls for a variable n: the same bits, without
  !> the call in the per-particle loops (it kept them scalar). A negative n takes x**n.
  elemental real(wp) function ipow(x, n) result(y)
    real(wp), intent(in) :: x
    integer, intent(in) :: n
    real(wp) :: a
    integer :: k
    if (n == 7) then
       ! Tait's gamma: the three products of the loop below, unrolled
       a = x * x
       y = (x * a) * (a * a)
       return
    end if
    if (n < 0) then
       y = x**n
       return
    end if
    a = x
    k = n
    y = merge(x, 1.0_wp, mod(k, 2) == 1)
    k = k / 2
    do while (k > 0)
       a = a * a
       if (mod(k, 2) == 1) y = y * a
       k = k / 2
    end do
  end function ipow

  !> p and cs of one particle for the configured EoS.
  !> Tait (Eq. 8); Morris et al. (1997) linear p = c0^2 (rho - rho0), cs = c0;
  !> ideal gas p = rho (gamma - 1) e, cs = sqrt(gamma p / rho).
  elemental subroutine eos_point(i_eos, rho, te, b, rho0, gamma, cs0, p, cs)
    integer, intent(in) :: i_eos
    real(wp), intent(in) :: rho, te, b, rho0, gamma, cs0
    real(wp), intent(out) :: p, cs
    select case (i_eos)
    case (eos_morris)
       p = cs0 * cs0 * (rho - rho0)
       cs = cs0
    case (eos_ideal_gas)
       p = rho * (gamma - 1.0_wp) * te
       cs = sqrt(gamma * max(p, 0.0_wp) / rho)
    case default
       call eos_pressure(rho, b, rho0, nint(gamma), cs0, p, cs)
    end select
  end subroutine eos_point

  !> Inverse of the Tait equation: rho = rho0 (1 + p/B)^(1/gamma).
  elemental real(wp) function eos_density_from_pressure(p, b, rho0, gamma) result(rho)
    real(wp), intent(in) :: p, b, rho0, gamma
    rho = rho0 * (1.0_wp + p / b)**(1.0_wp / gamma)
  end function eos_density_from_pressure

  !> p and cs of particles n1..n2 from their density (and thermal energy).
  subroutine eos_update(cfg, st, n1, n2)
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    integer, intent(in) :: n1, n2
    integer :: i, igamma
    if (cfg%i_eos == eos_tait) then
       igamma = nint(cfg%gamma)
       !$omp parallel do schedule(static)
       do i = n1, n2
          call eos_pressure(st%rho(i), cfg%b_tait, cfg%rho0, igamma, st%cs0, st%p(i), st%cs(i))
       end do
       !$omp end parallel do
    else
       !$omp parallel do schedule(static)
       do i = n1, n2
          call eos_point(cfg%i_eos, st%rho(i), st%te(i), cfg%b_tait, cfg%rho0, cfg%gamma, st%cs0, &
               st%p(i), st%cs(i))
       end do
       !$omp end parallel do
    end if
  end subroutine eos_update
end module sph_eos

!> The temperature consistency equation (docs/model.md section 4; paper eqs 31,
!> 48-50, 68):
!>
!>     xi = phi * exp(-xi),   phi >= 0,
!>
!> whose root is the principal branch of the Lambert W function,
!> xi = W0(phi).  xi = alpha*dT is the dimensionless temperature rise and
!> phi = 2*alpha*eta0*v0**2*s**2/lambda (s the local slope).
!>
!> Method.  Newton's method on the logarithmic form
!>
!>     f(w) = w + ln(w) - ln(phi) = 0,   f'(w) = 1 + 1/w,
!>
!> written as  w <- w - w/(1+w) * (w - ln(phi/w)).  It never forms exp(w)
!> and never forms phi*anything, so nothing can overflow for any finite
!> phi (phi/w ~ exp(w) is below phi once phi > e, and near 1 for small
!> phi); writing it as a correction to w keeps the
!> rounding error of the last step at about one ulp.  The starting guess
!> is Winitzki's approximation
!>
!>     w0 = L * (1 - ln(1 + L)/(2 + L)),   L = ln(1 + phi)
!>
!> (relative error below 2 % for every phi >= 0, phi - phi**2 at 0 and
!> ln(phi) - ln(ln(phi)) at infinity), with L computed as an accurate
!> log1p so that the guess never collapses to 0 for tiny phi.  Newton
!> converges quadratically from there: 2e-2 -> 1e-4 -> 3e-9 -> rounding, so
!> NEWTON_STEPS = 3 fixed steps suffice for every phi from the smallest
!> subnormal to huge(phi) (relative error about 1 ulp, <= 2.5e-16, against
!> a long-double reference; <= 4.5e-16 against scipy.special.lambertw).
!> The step count is fixed and the special cases are selected in a
!> separate pass, so the loop over values in `solve_consistency` has no
!> data-dependent branches and vectorises (with -fno-math-errno, log goes
!> to glibc's libmvec).
!>
!> Special values: phi = 0 gives 0 exactly, phi = +inf gives +inf, NaN
!> gives NaN; phi < 0 (outside the model) gives NaN.
module pyfric_thermal
    use pyfric_kinds, only: dp
    implicit none
    private
    public :: consistency_root, solve_consistency
    public :: THERM_OK, THERM_BAD_SIZE, THERM_BAD_PHI

    integer, parameter :: THERM_OK = 0
    integer, parameter :: THERM_BAD_SIZE = 1
    integer, parameter :: THERM_BAD_PHI = 2

    !> Newton steps from Winitzki's guess (see the module header).
    integer, parameter :: NEWTON_STEPS = 3

contains

    !> xi = W0(phi), the root of xi = phi*exp(-xi) for phi >= 0 (eq 50).
    !>
    !> Elemental and pure: call it per site from other kernels
    !> (`use pyfric_thermal, only: consistency_root`).  It is the scalar
    !> face of `solve_consistency` (same code, same bits); for many values
    !> at once call that, whose loop vectorises.
    elemental function consistency_root(phi) result(xi)
        real(dp), intent(in) :: phi
        real(dp) :: xi
        real(dp) :: x(1)
        integer :: status

        call solve_consistency(1, [phi], x, status)
        xi = x(1)
    end function consistency_root

    !> xi(i) = W0(phi(i)), i = 1 .. n; status THERM_BAD_PHI if some
    !> phi(i) < 0 (those xi(i) are NaN; the others are still solved).
    !>
    !> Two passes: the iteration (special values come out NaN), then the
    !> special values.  Written as one loop, gcc (with the default
    !> -ftrapping-math) sinks the iteration into the non-special branch of
    !> the select and the loop no longer vectorises.
    pure subroutine solve_consistency(n, phi, xi, status)
        integer, intent(in) :: n
        real(dp), intent(in) :: phi(n)
        real(dp), intent(out) :: xi(n)
        integer, intent(out) :: status
        integer :: i

        status = THERM_OK
        if (n < 0) then
            status = THERM_BAD_SIZE
            return
        end if
        do i = 1, n
            xi(i) = newton(phi(i))
        end do
        do i = 1, n
            ! 0 and +inf are fixed points the iteration cannot reach (0/0,
            ! inf/inf); NaN (and phi < 0, through log) is already NaN.
            xi(i) = merge(phi(i), xi(i), phi(i) > huge(phi))
            ! (phi == 0, spelt without == to keep -Wcompare-reals quiet)
            xi(i) = merge(0.0_dp, xi(i), phi(i) >= 0.0_dp .and. phi(i) <= 0.0_dp)
        end do
        if (any(phi < 0.0_dp)) status = THERM_BAD_PHI
    end subroutine solve_consistency

    !> Winitzki's guess and NEWTON_STEPS Newton steps on the log form, for
    !> 0 < phi < inf.  Straight-line code: no branch, no select.  Private
    !> and called once, so gcc inlines it into the loop above (a public
    !> procedure "can be overwritten at link time" under -fPIC and is not).
    elemental function newton(phi) result(w)
        real(dp), intent(in) :: phi
        real(dp) :: w
        real(dp) :: u, l1
        integer :: k

        ! Winitzki's formula with L = log1p(phi), written as
        ! log(u) - ((u - 1) - phi)/u, u = 1 + phi (Fortran has no log1p;
        ! the correction term restores the digits that 1 + phi loses, so
        ! that L = phi for tiny phi and the guess never underflows to 0).
        u = 1.0_dp + phi
        l1 = log(u) - ((u - 1.0_dp) - phi) / u
        w = l1 * (1.0_dp - log(1.0_dp + l1) / (2.0_dp + l1))

        ! Fully unrolled, so that the loop over values is straight-line.
        !GCC$ unroll NEWTON_STEPS
        do k = 1, NEWTON_STEPS
            w = w - w / (1.0_dp + w) * (w - log(phi / w))
        end do
    end function newton

end module pyfric_thermal

!> The only file f2py reads: thin, plain wrappers around the pyfric
!> modules, compiled into the extension pyfric._kernels.
!>
!> Rules (so that f2py understands every line and nothing can crash the
!> interpreter): explicit-shape arrays, every size an explicit argument,
!> `double precision` instead of real(dp), an integer status out.  Input
!> validation happens in Python before these are called; the kernels still
!> check sizes and report through `status` rather than stopping.

subroutine surface_synthesize(n, m, nr, hurst, rms_height, phases, z, status)
    use pyfric_surface, only: synthesize
    implicit none
    integer, intent(in) :: n, m, nr
    double precision, intent(in) :: hurst, rms_height
    double precision, intent(in) :: phases(m, nr)
    double precision, intent(out) :: z(n, nr)
    integer, intent(out) :: status

    if (m /= n / 2) then
        z = 0.0d0
        status = 1
        return
    end if
    call synthesize(n, nr, hurst, rms_height, phases, z, status)
end subroutine surface_synthesize

subroutine thermal_solve(n, phi, xi, status)
    ! xi = W0(phi), the root of xi = phi*exp(-xi) (paper eq 50), for n
    ! values.  Pure arithmetic, so the GIL is released while it runs.
    use pyfric_thermal, only: solve_consistency
    implicit none
    !f2py threadsafe
    integer, intent(in) :: n
    double precision, intent(in) :: phi(n)
    double precision, intent(out) :: xi(n)
    integer, intent(out) :: status

    call solve_consistency(n, phi, xi, status)
end subroutine thermal_solve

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

!> Steady states of the Kelvin chain on one profile for nl cases ("lanes",
!> docs/model.md sections 3, 4 and 6): lane l has indentation d(l) (m, any
!> sign: it is measured from the mean line, and a lane with
!> max(d - z0) <= 0 has no contact) and velocity v(lane_v(l)) (m/s, >= 0),
!> lane_v(l) in 1..nv.  A grid d(nd) x v(nv) is nl = nd*nv lanes; load
!> control passes one indentation per (load, velocity) and, later, only the
!> lanes still iterating.  Each velocity's rates (and with heating its
!> per-site consistency solves) are computed once for all its lanes.
!> periodic: 1 periodic profile, 0 single asperity (material enters at the
!> right end).  heat_coef = 2 alpha eta0 / lambda (s^2/m^2), 0 for no
!> heating: phi = heat_coef v^2 s^2 at a site of forward slope s.
!> ambient: 0 -- free relaxation keeps the viscosity of the last contact
!> ("carried"), 1 -- free relaxation at eta0 ("ambient").
!> Outputs per lane (nl): normal force fn (N), signed tangential sum
!> fxs = sum f*slope (N), contact count nc, sum of contact slope**2 s2,
!> sum and max over contact sites of xi = alpha dT (xisum, ximax).
!> status: 0 ok, 1 bad sizes or velocity index, 2 bad parameters,
!> 3 a velocity so large that exp(-dt/tau) rounds to 1 (refused in Python
!> long before, see pyfric.contact).
subroutine chain_lanes(n, z0, dx, periodic, nv, v, nl, d, lane_v, &
                       shear_modulus, viscosity, heat_coef, ambient, fn, fxs, &
                       nc, s2, xisum, ximax, status)
    use pyfric_chain, only: steady_lanes
    implicit none
    integer, intent(in) :: n, periodic, nv, nl, ambient
    integer, intent(in) :: lane_v(nl)
    double precision, intent(in) :: z0(n), dx, v(nv), d(nl)
    double precision, intent(in) :: shear_modulus, viscosity, heat_coef
    double precision, intent(out) :: fn(nl), fxs(nl), s2(nl)
    double precision, intent(out) :: xisum(nl), ximax(nl)
    integer, intent(out) :: nc(nl)
    integer, intent(out) :: status
    double precision :: ncd(nl)
!f2py threadsafe

    call steady_lanes(n, z0, dx, periodic /= 0, nv, v, nl, d, lane_v, &
                      shear_modulus, viscosity, heat_coef, ambient /= 0, fn, &
                      fxs, ncd, s2, xisum, ximax, status)
    nc = nint(ncd)
end subroutine chain_lanes

!> The per-site rates of every velocity v(1:nv) on profile z0 for
!> chain_lanes_rated: tau/dt, the decay factor exp(-dt/tau) a contact hands
!> on, and xi, each (nr, nv) with nr = n + mod(n, 2) rows in the kernel's
!> own site order; heated(j) = 1 where velocity j is heated.  Arguments
!> and status as chain_lanes.  Load control calls it once and the lane
!> kernel many times: the rates depend on the profile, the velocities and
!> the material, not on the indentations.
subroutine chain_rates(n, z0, dx, periodic, nv, v, shear_modulus, viscosity, &
                       heat_coef, ambient, nr, ratio, decay, xi, heated, status)
    use pyfric_chain, only: velocity_rates
    implicit none
    integer, intent(in) :: n, periodic, nv, ambient, nr
    double precision, intent(in) :: z0(n), dx, v(nv)
    double precision, intent(in) :: shear_modulus, viscosity, heat_coef
    double precision, intent(out) :: ratio(nr, nv), decay(nr, nv), xi(nr, nv)
    integer, intent(out) :: heated(nv)
    integer, intent(out) :: status
!f2py threadsafe

    call velocity_rates(n, z0, dx, periodic /= 0, nv, v, shear_modulus, viscosity, &
                        heat_coef, ambient /= 0, nr, ratio, decay, xi, heated, status)
end subroutine chain_rates

!> chain_lanes with the rates of chain_rates for the same z0, dx,
!> periodic, v, material and ambient (not checked: the caller keeps them
!> together): the same results, bit for bit, without computing the rates.
subroutine chain_lanes_rated(n, z0, dx, periodic, nv, v, nl, d, lane_v, &
                             shear_modulus, viscosity, heat_coef, ambient, nr, &
                             ratio, decay, xi, heated, fn, fxs, nc, s2, xisum, &
                             ximax, status)
    use pyfric_chain, only: steady_lanes_rated
    implicit none
    integer, intent(in) :: n, periodic, nv, nl, ambient, nr
    integer, intent(in) :: lane_v(nl), heated(nv)
    double precision, intent(in) :: z0(n), dx, v(nv), d(nl)
    double precision, intent(in) :: shear_modulus, viscosity, heat_coef
    double precision, intent(in) :: ratio(nr, nv), decay(nr, nv), xi(nr, nv)
    double precision, intent(out) :: fn(nl), fxs(nl), s2(nl)
    double precision, intent(out) :: xisum(nl), ximax(nl)
    integer, intent(out) :: nc(nl)
    integer, intent(out) :: status
    double precision :: ncd(nl)
!f2py threadsafe

    call steady_lanes_rated(n, z0, dx, periodic /= 0, nv, v, nl, d, lane_v, &
                            shear_modulus, viscosity, heat_coef, ambient /= 0, nr, &
                            ratio, decay, xi, heated, fn, fxs, ncd, s2, xisum, &
                            ximax, status)
    nc = nint(ncd)
end subroutine chain_lanes_rated

!> One steady state (d, v) with the state of every site: compression w(n)
!> (m), force f(n) (N), contact flag contact(n), xi(n) = alpha dT at
!> contact sites (0 elsewhere).  Arguments and status as chain_lanes.
subroutine chain_profile(n, z0, dx, periodic, d, v, shear_modulus, viscosity, &
                         heat_coef, ambient, w, f, contact, xi, status)
    use pyfric_chain, only: steady_profile
    implicit none
    integer, intent(in) :: n, periodic, ambient
    double precision, intent(in) :: z0(n), dx, d, v, shear_modulus, viscosity
    double precision, intent(in) :: heat_coef
    double precision, intent(out) :: w(n), f(n), xi(n)
    integer, intent(out) :: contact(n)
    integer, intent(out) :: status
!f2py threadsafe

    call steady_profile(n, z0, dx, periodic /= 0, d, v, shear_modulus, &
                        viscosity, heat_coef, ambient /= 0, w, f, contact, &
                        xi, status)
end subroutine chain_profile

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

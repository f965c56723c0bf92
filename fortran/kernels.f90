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

!> Steady states of the Kelvin chain on one profile for a grid of
!> indentations d(nd) x velocities v(nv) (MODEL.md section 3).
!> periodic: 1 periodic profile, 0 single asperity (material enters at the
!> right end).  Outputs (nd, nv): normal force fn (N), signed tangential
!> sum fxs = sum f*slope (N), contact count nc, sum of contact slope**2 s2.
!> status: 0 ok, 1 bad sizes, 2 bad parameters.
subroutine chain_grid(n, z0, dx, periodic, nd, d, nv, v, shear_modulus, &
                      viscosity, fn, fxs, nc, s2, status)
    use pyfric_chain, only: forward_slopes, rates_isothermal, sweep_lanes
    implicit none
    integer, intent(in) :: n, periodic, nd, nv
    double precision, intent(in) :: z0(n), dx, d(nd), v(nv)
    double precision, intent(in) :: shear_modulus, viscosity
    double precision, intent(out) :: fn(nd, nv), fxs(nd, nv), s2(nd, nv)
    integer, intent(out) :: nc(nd, nv)
    integer, intent(out) :: status
    double precision :: slope(n), ratio(n), decay(n), xi(n)
    double precision :: ncd(nd), xisum(nd), ximax(nd), r, e
    logical :: per
    integer :: j
!f2py threadsafe

    fn = 0.0d0
    fxs = 0.0d0
    s2 = 0.0d0
    nc = 0
    status = 0
    if (n < 3 .or. nd < 1 .or. nv < 1) then
        status = 1
        return
    end if
    if (.not. (dx > 0.0d0 .and. shear_modulus > 0.0d0 .and. viscosity >= 0.0d0)) then
        status = 2
        return
    end if
    per = periodic /= 0
    call forward_slopes(n, z0, dx, per, slope)
    xi = 0.0d0
    do j = 1, nv
        call rates_isothermal(v(j), dx, shear_modulus, viscosity, r, e)
        ratio = r
        decay = e
        call sweep_lanes(n, z0, slope, per, nd, d, 4.0d0 * shear_modulus * dx, &
                         ratio, decay, xi, e, fn(:, j), fxs(:, j), &
                         ncd, s2(:, j), xisum, ximax)
        nc(:, j) = nint(ncd)
    end do
end subroutine chain_grid

!> One steady state (d, v) with the state of every site: compression w(n)
!> (m), force f(n) (N), contact flag contact(n).  status as chain_grid.
subroutine chain_profile(n, z0, dx, periodic, d, v, shear_modulus, viscosity, &
                         w, f, contact, status)
    use pyfric_chain, only: rates_isothermal, sweep_profile
    implicit none
    integer, intent(in) :: n, periodic
    double precision, intent(in) :: z0(n), dx, d, v, shear_modulus, viscosity
    double precision, intent(out) :: w(n), f(n)
    integer, intent(out) :: contact(n)
    integer, intent(out) :: status
    double precision :: ratio(n), decay(n), r, e

    w = 0.0d0
    f = 0.0d0
    contact = 0
    status = 0
    if (n < 3) then
        status = 1
        return
    end if
    if (.not. (dx > 0.0d0 .and. shear_modulus > 0.0d0 .and. viscosity >= 0.0d0)) then
        status = 2
        return
    end if
    call rates_isothermal(v, dx, shear_modulus, viscosity, r, e)
    ratio = r
    decay = e
    call sweep_profile(n, z0, periodic /= 0, d, 4.0d0 * shear_modulus * dx, &
                       ratio, decay, e, w, f, contact)
end subroutine chain_profile

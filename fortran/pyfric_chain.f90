!> Steady sliding of a chain of Kelvin elements over a rigid profile
!> (paper eqs 10-23; MODEL.md section 3 is the specification).
!>
!> Conventions: z0(i) rigid profile, g = d - z0(i) the interference,
!> w(i) >= 0 the elastomer's compression; material moves from site i+1 to
!> site i in one step dt = dx/v0.  Per site, from the state w(i+1):
!>   free step   wf = w(i+1) * exp(-dt/tau)                    (eq 18)
!>   contact     g > wf:  w(i) = g,
!>               f = k (g + (tau/dt)(g - w(i+1))), clipped at 0  (eq 13)
!>   free        otherwise: w(i) = wf, f = 0.
!>
!> Periodic profiles reach the exact steady state in one pass: the site of
!> largest g (smallest z0, first on ties) is in contact whenever g > 0
!> there, because a free compression only decays; the sweep starts from it
!> and visits every site once, ending on it.  Non-periodic profiles (single
!> asperities) take undeformed material in at the right end.
!>
!> Batching: the rates tau/dt and exp(-dt/tau) depend on the velocity (and,
!> with heating, on the site) but not on the indentation, so one sweep
!> carries one velocity and a vector of indentations -- the "lanes".  The
!> lane loop is innermost and branch-free so it vectorises; memory is
!> O(n + lanes).
!>
!> Free relaxation with heating (MODEL.md section 4): each lane carries
!> the decay factor it took at its last contact, decay(i) of that site.
!> The caller decides what that is: the site's own heated value
!> ("carried") or the ambient one for every site ("ambient").  Without
!> heating both are the isothermal model exactly, since every decay factor
!> is then the same number.  No mode flag reaches the lane loop, which
!> keeps it branch-free.
module pyfric_chain
    use pyfric_kinds, only: dp
    use pyfric_thermal, only: solve_consistency
    implicit none
    private
    ! Below these a compression (m) is zero and a decay factor is complete
    ! relaxation; chosen so that W_FLUSH * DECAY_MIN stays a normal number.
    real(dp), parameter :: W_FLUSH = 1.0e-200_dp
    real(dp), parameter :: DECAY_MIN = 1.0e-100_dp

    public :: forward_slopes, deepest_site, sweep_order, rates_isothermal, &
              sweep_lanes, sweep_profile, kelvin_step, check_chain_args, &
              site_rates

contains

    !> Forward slopes (z0(i+1) - z0(i))/dx.  Periodic: z0(n+1) = z0(1);
    !> otherwise the last site takes the backward difference.
    pure subroutine forward_slopes(n, z0, dx, periodic, slope)
        integer, intent(in) :: n
        real(dp), intent(in) :: z0(n), dx
        logical, intent(in) :: periodic
        real(dp), intent(out) :: slope(n)

        slope(1:n - 1) = (z0(2:n) - z0(1:n - 1)) / dx
        if (periodic) then
            slope(n) = (z0(1) - z0(n)) / dx
        else
            slope(n) = slope(n - 1)
        end if
    end subroutine forward_slopes

    !> The site of smallest z0 (largest interference), first on ties.
    pure integer function deepest_site(n, z0) result(i0)
        integer, intent(in) :: n
        real(dp), intent(in) :: z0(n)
        i0 = minloc(z0, dim=1)
    end function deepest_site

    !> The order in which sites are visited.  Periodic: i0-1, i0-2, ..., 1,
    !> n, ..., i0 (i0 the deepest site, whose state starts the sweep);
    !> otherwise n, n-1, ..., 1 (material enters at the right end).
    pure subroutine sweep_order(n, z0, periodic, order)
        integer, intent(in) :: n
        real(dp), intent(in) :: z0(n)
        logical, intent(in) :: periodic
        integer, intent(out) :: order(n)
        integer :: i, i0

        i0 = n + 1
        if (periodic) i0 = deepest_site(n, z0)
        order(1:i0 - 1) = [(i, i = i0 - 1, 1, -1)]
        order(i0:n) = [(i, i = n, i0, -1)]
    end subroutine sweep_order

    !> tau/dt and exp(-dt/tau) for viscosity eta at speed v (v = 0: both 0,
    !> the elastic limit).
    elemental subroutine rates_isothermal(v, dx, shear_modulus, eta, &
                                          ratio, decay)
        real(dp), intent(in) :: v, dx, shear_modulus, eta
        real(dp), intent(out) :: ratio, decay

        ratio = eta * v / (shear_modulus * dx)
        decay = 0.0_dp
        ! dt/tau > 230: relaxation is complete within one step.
        if (ratio > 1.0_dp / 230.0_dp) decay = exp(-1.0_dp / ratio)
        if (decay < DECAY_MIN) decay = 0.0_dp
    end subroutine rates_isothermal

    !> One site of one lane (eqs 13, 18).  ec is the lane's decay factor for
    !> the free step; a contact replaces it by `decay`, the site's.
    !> c is 1 in contact, 0 free.
    !>
    !> The selections are written as blends c*a + (1-c)*b rather than with
    !> MERGE: gfortran 12 turns several MERGEs on one mask into control flow
    !> that stops the lane loop from vectorising.  For c in {0, 1} and finite
    !> operands the blend is exact (1*a + 0*b = a to the last bit).
    elemental subroutine kelvin_step(g, ratio, decay, kspring, w, ec, f, c)
        real(dp), intent(in) :: g, ratio, decay, kspring
        real(dp), intent(inout) :: w, ec
        real(dp), intent(out) :: f, c
        real(dp) :: wf

        wf = w * ec
        ! Flush compressions below W_FLUSH to zero.  With decay factors
        ! either 0 or >= DECAY_MIN (see rates_isothermal) the product of a
        ! kept compression and a decay factor is >= 1e-300, so no operation
        ! ever makes a subnormal number -- each of which costs ~100 cycles
        ! on x86 and made the kernel 10x slower.  No interference is within
        ! 1e-200 m of zero, so no contact decision changes.
        wf = wf * merge(1.0_dp, 0.0_dp, wf >= W_FLUSH)
        c = merge(1.0_dp, 0.0_dp, g > wf)
        f = c * max(kspring * (g + ratio * (g - w)), 0.0_dp)
        w = c * g + (1.0_dp - c) * wf
        ec = c * decay + (1.0_dp - c) * ec
    end subroutine kelvin_step

    !> State of one lane before its first step.  Periodic: that of the
    !> deepest site i0 (interference g0, decay factor decay_i0), in contact
    !> wherever g0 > 0; otherwise undeformed material at the ambient decay.
    elemental subroutine start_state(periodic, g0, decay_i0, decay0, w, ec)
        logical, intent(in) :: periodic
        real(dp), intent(in) :: g0, decay_i0, decay0
        real(dp), intent(out) :: w, ec

        w = 0.0_dp
        ec = decay0
        if (periodic .and. g0 > 0.0_dp) then
            w = g0
            ec = decay_i0
        end if
    end subroutine start_state

    !> Steady state for one velocity and nd indentations (lanes).
    !>
    !> ratio(i), xi(i): tau/dt and the dimensionless temperature rise at
    !> site i when it is in contact; decay(i): the decay factor a lane takes
    !> from a contact at site i; decay0: that of material that has not
    !> touched (ambient viscosity).
    !> Outputs per lane: fn = sum f, fxs = sum f*slope (signed), nc = number
    !> of contact sites, s2 = sum of slope**2 over contact sites, xisum and
    !> ximax = sum and max of xi over contact sites.
    pure subroutine sweep_lanes(n, z0, slope, periodic, nd, d, kspring, &
                                ratio, decay, xi, decay0, &
                                fn, fxs, nc, s2, xisum, ximax)
        integer, intent(in) :: n, nd
        real(dp), intent(in) :: z0(n), slope(n), d(nd), kspring
        real(dp), intent(in) :: ratio(n), decay(n), xi(n), decay0
        logical, intent(in) :: periodic
        real(dp), intent(out) :: fn(nd), fxs(nd), nc(nd), s2(nd)
        real(dp), intent(out) :: xisum(nd), ximax(nd)
        real(dp) :: w(nd), ec(nd), f, c, g, wf
        integer :: order(n), step, i, i0, l

        fn = 0.0_dp
        fxs = 0.0_dp
        nc = 0.0_dp
        s2 = 0.0_dp
        xisum = 0.0_dp
        ximax = 0.0_dp
        call sweep_order(n, z0, periodic, order)
        i0 = order(n)
        call start_state(periodic, d - z0(i0), decay(i0), decay0, w, ec)
        if (all(xi == 0.0_dp) .and. all(decay == decay0)) then
            ! No heating: every lane keeps decay0 and xi = 0, so the step
            ! needs neither the carried decay factor nor the xi sums.  This
            ! is kelvin_step written out with MERGE, which (with
            ! -fno-trapping-math) vectorises to masked moves and halves the
            ! cost of the common isothermal case.  Both forms are exact
            ! selections of the same arithmetic, so they agree to the bit
            ! (tests/test_heated.py compares them).
            do step = 1, n
                i = order(step)
                do l = 1, nd
                    g = d(l) - z0(i)
                    wf = w(l) * decay0
                    wf = merge(wf, 0.0_dp, wf >= W_FLUSH)
                    f = merge(max(kspring * (g + ratio(i) * (g - w(l))), 0.0_dp), &
                              0.0_dp, g > wf)
                    c = merge(1.0_dp, 0.0_dp, g > wf)
                    w(l) = merge(g, wf, g > wf)
                    fn(l) = fn(l) + f
                    fxs(l) = fxs(l) + f * slope(i)
                    nc(l) = nc(l) + c
                    s2(l) = s2(l) + c * slope(i)**2
                end do
            end do
            return
        end if
        do step = 1, n
            i = order(step)
            do l = 1, nd
                call kelvin_step(d(l) - z0(i), ratio(i), decay(i), kspring, &
                                 w(l), ec(l), f, c)
                fn(l) = fn(l) + f
                fxs(l) = fxs(l) + f * slope(i)
                nc(l) = nc(l) + c
                s2(l) = s2(l) + c * slope(i)**2
                xisum(l) = xisum(l) + c * xi(i)
                ximax(l) = max(ximax(l), c * xi(i))
            end do
        end do
    end subroutine sweep_lanes

    !> One case (indentation d), keeping the state of every site: the
    !> deformed surface u(i) = d - w(i) relative to the rigid reference,
    !> reported as w(i), the force f(i) and the contact flag (1 or 0).
    pure subroutine sweep_profile(n, z0, periodic, d, kspring, ratio, decay, &
                                  decay0, w, f, contact)
        integer, intent(in) :: n
        real(dp), intent(in) :: z0(n), d, kspring, ratio(n), decay(n), decay0
        logical, intent(in) :: periodic
        real(dp), intent(out) :: w(n), f(n)
        integer, intent(out) :: contact(n)
        real(dp) :: wl, ec, c
        integer :: order(n), step, i, i0

        call sweep_order(n, z0, periodic, order)
        i0 = order(n)
        call start_state(periodic, d - z0(i0), decay(i0), decay0, wl, ec)
        do step = 1, n
            i = order(step)
            call kelvin_step(d - z0(i), ratio(i), decay(i), kspring, &
                             wl, ec, f(i), c)
            w(i) = wl
            contact(i) = nint(c)
        end do
    end subroutine sweep_profile

    !> Status for the chain wrappers: 1 bad sizes, 2 bad parameters, else 0.
    pure subroutine check_chain_args(n, cases, dx, shear_modulus, &
                                     viscosity, heat_coef, status)
        integer, intent(in) :: n, cases
        real(dp), intent(in) :: dx, shear_modulus, viscosity, heat_coef
        integer, intent(out) :: status

        status = 0
        if (n < 3 .or. cases < 1) then
            status = 1
        else if (.not. (dx > 0.0_dp .and. shear_modulus > 0.0_dp .and. &
                        viscosity >= 0.0_dp .and. heat_coef >= 0.0_dp)) then
            status = 2
        end if
    end subroutine check_chain_args

    !> Per-site rates for one velocity (MODEL.md section 4).  Without heating
    !> every site has the ambient tau/dt and decay factor and xi = 0.  With
    !> heating, a contact site of slope s has xi = W(heat_coef v^2 s^2) and
    !> eta = eta0 exp(-xi); the decay factor a lane takes from it is that
    !> site's ("carried") or the ambient one ("ambient").  The solves happen
    !> once per velocity and serve every indentation of the batch.
    pure subroutine site_rates(n, slope, v, dx, shear_modulus, viscosity, &
                               heat_coef, ambient, ratio, decay, xi, decay0)
        integer, intent(in) :: n
        real(dp), intent(in) :: slope(n), v, dx, shear_modulus, viscosity
        real(dp), intent(in) :: heat_coef
        logical, intent(in) :: ambient
        real(dp), intent(out) :: ratio(n), decay(n), xi(n), decay0
        real(dp) :: r0
        integer :: st

        call rates_isothermal(v, dx, shear_modulus, viscosity, r0, decay0)
        if (heat_coef > 0.0_dp .and. v > 0.0_dp) then
            call solve_consistency(n, heat_coef * v**2 * slope**2, xi, st)
            call rates_isothermal(v, dx, shear_modulus, viscosity * exp(-xi), &
                                  ratio, decay)
            ! A site whose tau equals the ambient one takes the ambient
            ! decay factor itself: the vectorised exp above may differ from
            ! the scalar one in the last bit, and negligible heating must
            ! give the isothermal numbers exactly.
            where (ratio == r0) decay = decay0
            if (ambient) decay = decay0
        else
            xi = 0.0_dp
            ratio = r0
            decay = decay0
        end if
    end subroutine site_rates

end module pyfric_chain

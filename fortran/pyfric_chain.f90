!> Steady sliding of a chain of Kelvin elements over a rigid profile
!> (paper eqs 10-23; docs/model.md section 3 is the specification).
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
!> Batching: every (d, v) case is a "lane"; the lane loop is innermost and
!> branch-free so it vectorises, and memory is O(n + lanes).  The profile
!> and its slopes are first copied into visiting order, so the site loop
!> reads them contiguously.
!>   - Isothermal: the rates tau/dt and exp(-dt/tau) depend on the
!>     velocity only, so each lane carries its own pair and the whole grid
!>     is one list of lanes, swept LANE_BLOCK at a time with the block's
!>     state in registers (sweep_isothermal).
!>   - Heated: the rates depend on the site as well, so one sweep carries
!>     one velocity and its indentations (sweep_lanes).
!> Every lane runs the same arithmetic whatever its neighbours, so a case
!> gives the same bits alone or in any grid.
!>
!> Forces are accumulated as f/k (metres) and multiplied by the spring
!> constant k = 4 G dx once per lane: k > 0, so max(k t, 0) = k max(t, 0),
!> and the multiplication leaves the lane loop.
!>
!> Subnormal numbers: a free compression decays geometrically and would
!> pass through the subnormal range, where each operation costs ~100
!> cycles on x86.  The drivers (steady_grid, steady_profile) therefore run
!> with IEEE underflow set to flush-to-zero where the processor supports
!> it; Fortran restores the caller's mode when they return.  A compression
!> below 2.2e-308 m is zero for every purpose here, so no result changes;
!> where the mode is not available the numbers are the same, only slower.
!>
!> Free relaxation with heating (docs/model.md section 4): each lane carries
!> the decay factor it took at its last contact, decay(i) of that site.
!> The caller decides what that is: the site's own heated value
!> ("carried") or the ambient one for every site ("ambient").  Without
!> heating both are the isothermal model exactly, since every decay factor
!> is then the same number.  No mode flag reaches the lane loop, which
!> keeps it branch-free.
module pyfric_chain
    use, intrinsic :: ieee_arithmetic, only: ieee_support_underflow_control, &
                                             ieee_set_underflow_mode
    use pyfric_kinds, only: dp
    use pyfric_thermal, only: solve_consistency
    implicit none
    private
    ! Lanes per block of the isothermal sweep: 32 doubles are four AVX-512
    ! registers per quantity, and the six per-lane quantities (compression,
    ! indentation, two rates, two force sums) plus two contact sums fill
    ! the register file without spilling.  Measured on the 32 x 64
    ! benchmark grid: 16 lanes 0.29 ns, 24 0.28, 32 0.27 per site update,
    ! 8 lanes 2.1 (latency-bound).
    integer, parameter :: LANE_BLOCK = 32

    ! The drivers behind pyfric._kernels; everything else is their detail.
    public :: steady_grid, steady_profile

contains

    !> Spring constant of one site, k = 4 G dx (N/m; docs/model.md section 3,
    !> the method of dimensionality reduction for an incompressible body).
    elemental real(dp) function spring_constant(shear_modulus, dx) result(k)
        real(dp), intent(in) :: shear_modulus, dx
        k = 4.0_dp * shear_modulus * dx
    end function spring_constant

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
        ! dt/tau > 230: relaxation is complete within one step (the factor
        ! would be below 1e-100).
        if (ratio > 1.0_dp / 230.0_dp) decay = exp(-1.0_dp / ratio)
    end subroutine rates_isothermal

    !> One site of one lane (eqs 13, 18), the heated form.  ec is the
    !> lane's decay factor for the free step; a contact replaces it by
    !> `decay`, the site's.  p = f/k (m), c is 1 in contact, 0 free.
    !>
    !> The selections are written as blends c*a + (1-c)*b rather than with
    !> MERGE: gfortran 12 turns several MERGEs on one mask into control flow
    !> that stops the lane loop from vectorising.  For c in {0, 1} and finite
    !> operands the blend is exact (1*a + 0*b = a to the last bit), so this
    !> is the same arithmetic as the isothermal step in sweep_block.
    elemental subroutine kelvin_step(g, ratio, decay, w, ec, p, c)
        real(dp), intent(in) :: g, ratio, decay
        real(dp), intent(inout) :: w, ec
        real(dp), intent(out) :: p, c
        real(dp) :: wf

        wf = w * ec
        c = merge(1.0_dp, 0.0_dp, g > wf)
        p = c * max(g + ratio * (g - w), 0.0_dp)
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

    !> Isothermal steady state of LANE_BLOCK lanes, lane l with indentation
    !> d(l), tau/dt ratio(l) and decay factor decay(l).  zs, ss: profile
    !> and forward slopes in visiting order (the deepest site last).
    !> Outputs per lane: ps = sum f/k, pxs = sum (f/k)*slope (signed),
    !> nc = number of contact sites, s2 = sum of slope**2 over them.
    !>
    !> The fixed block size lets the compiler keep all eight per-lane
    !> quantities in vector registers for the whole sweep; with a run-time
    !> lane count they went through memory on every site (0.53 ns per site
    !> update instead of 0.27).  The step is kelvin_step with ec = decay,
    !> written with MERGE, which -fno-trapping-math turns into masked moves.
    pure subroutine sweep_block(n, zs, ss, periodic, d, ratio, decay, &
                                ps, pxs, nc, s2)
        integer, intent(in) :: n
        real(dp), intent(in) :: zs(n), ss(n)
        logical, intent(in) :: periodic
        real(dp), intent(in) :: d(LANE_BLOCK), ratio(LANE_BLOCK), decay(LANE_BLOCK)
        real(dp), intent(out) :: ps(LANE_BLOCK), pxs(LANE_BLOCK)
        real(dp), intent(out) :: nc(LANE_BLOCK), s2(LANE_BLOCK)
        real(dp) :: w(LANE_BLOCK), ec(LANE_BLOCK), g, wf, p, c, zi, si, si2
        integer :: step, l

        ps = 0.0_dp
        pxs = 0.0_dp
        nc = 0.0_dp
        s2 = 0.0_dp
        call start_state(periodic, d - zs(n), decay, decay, w, ec)
        do step = 1, n
            zi = zs(step)
            si = ss(step)
            si2 = si * si
            do l = 1, LANE_BLOCK
                g = d(l) - zi
                wf = w(l) * decay(l)
                p = merge(max(g + ratio(l) * (g - w(l)), 0.0_dp), 0.0_dp, g > wf)
                c = merge(1.0_dp, 0.0_dp, g > wf)
                w(l) = merge(g, wf, g > wf)
                ps(l) = ps(l) + p
                pxs(l) = pxs(l) + p * si
                nc(l) = nc(l) + c
                s2(l) = s2(l) + c * si2
            end do
        end do
    end subroutine sweep_block

    !> Isothermal steady states of nl lanes (see sweep_block), LANE_BLOCK
    !> at a time.  The last, partial block is filled with copies of its
    !> first lane, whose results are discarded; lanes never interact, so
    !> the padding changes no bit of the others.
    pure subroutine sweep_isothermal(n, zs, ss, periodic, nl, d, ratio, decay, &
                                     ps, pxs, nc, s2)
        integer, intent(in) :: n, nl
        real(dp), intent(in) :: zs(n), ss(n), d(nl), ratio(nl), decay(nl)
        logical, intent(in) :: periodic
        real(dp), intent(out) :: ps(nl), pxs(nl), nc(nl), s2(nl)
        real(dp), dimension(LANE_BLOCK) :: bd, br, be, bps, bpxs, bnc, bs2
        integer :: first, last, m

        do first = 1, nl, LANE_BLOCK
            last = min(first + LANE_BLOCK - 1, nl)
            m = last - first + 1
            bd = d(first)
            br = ratio(first)
            be = decay(first)
            bd(1:m) = d(first:last)
            br(1:m) = ratio(first:last)
            be(1:m) = decay(first:last)
            call sweep_block(n, zs, ss, periodic, bd, br, be, bps, bpxs, bnc, bs2)
            ps(first:last) = bps(1:m)
            pxs(first:last) = bpxs(1:m)
            nc(first:last) = bnc(1:m)
            s2(first:last) = bs2(1:m)
        end do
    end subroutine sweep_isothermal

    !> Heated steady state for one velocity and nd indentations (lanes).
    !>
    !> zs, ss: profile and slopes in visiting order; ratio(i), xi(i): tau/dt
    !> and the dimensionless temperature rise at the i-th visited site when
    !> it is in contact; decay(i): the decay factor a lane takes from a
    !> contact there; decay0: that of material that has not touched
    !> (ambient viscosity).
    !> Outputs per lane: ps, pxs, nc, s2 as sweep_block; xisum and ximax =
    !> sum and max of xi over contact sites.
    pure subroutine sweep_lanes(n, zs, ss, periodic, nd, d, ratio, decay, xi, &
                                decay0, ps, pxs, nc, s2, xisum, ximax)
        integer, intent(in) :: n, nd
        real(dp), intent(in) :: zs(n), ss(n), d(nd)
        real(dp), intent(in) :: ratio(n), decay(n), xi(n), decay0
        logical, intent(in) :: periodic
        real(dp), intent(out) :: ps(nd), pxs(nd), nc(nd), s2(nd)
        real(dp), intent(out) :: xisum(nd), ximax(nd)
        real(dp) :: w(nd), ec(nd), p, c
        integer :: step, l

        ps = 0.0_dp
        pxs = 0.0_dp
        nc = 0.0_dp
        s2 = 0.0_dp
        xisum = 0.0_dp
        ximax = 0.0_dp
        call start_state(periodic, d - zs(n), decay(n), decay0, w, ec)
        do step = 1, n
            do l = 1, nd
                call kelvin_step(d(l) - zs(step), ratio(step), decay(step), &
                                 w(l), ec(l), p, c)
                ps(l) = ps(l) + p
                pxs(l) = pxs(l) + p * ss(step)
                nc(l) = nc(l) + c
                s2(l) = s2(l) + c * (ss(step) * ss(step))
                xisum(l) = xisum(l) + c * xi(step)
                ximax(l) = max(ximax(l), c * xi(step))
            end do
        end do
    end subroutine sweep_lanes

    !> One case (indentation d), keeping the state of every site, all in
    !> visiting order: compression w(i) (the deformed surface is d - w
    !> relative to the rigid reference), p(i) = f/k and the contact flag.
    pure subroutine sweep_profile(n, zs, periodic, d, ratio, decay, decay0, &
                                  w, p, contact)
        integer, intent(in) :: n
        real(dp), intent(in) :: zs(n), d, ratio(n), decay(n), decay0
        logical, intent(in) :: periodic
        real(dp), intent(out) :: w(n), p(n)
        integer, intent(out) :: contact(n)
        real(dp) :: wl, ec, c
        integer :: step

        call start_state(periodic, d - zs(n), decay(n), decay0, wl, ec)
        do step = 1, n
            call kelvin_step(d - zs(step), ratio(step), decay(step), &
                             wl, ec, p(step), c)
            w(step) = wl
            contact(step) = nint(c)
        end do
    end subroutine sweep_profile

    !> Status for the chain drivers: 1 bad sizes, 2 bad parameters, else 0.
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

    !> Per-site rates for one velocity (docs/model.md section 4), for the sites
    !> whose forward slopes are `slope` (in any order; the outputs follow
    !> it).  Without heating every site has the ambient tau/dt and decay
    !> factor and xi = 0.  With heating, a contact site of slope s has
    !> xi = W(heat_coef v^2 s^2) and eta = eta0 exp(-xi); the decay factor
    !> a lane takes from it is that site's ("carried") or the ambient one
    !> ("ambient").  The solves happen once per velocity and serve every
    !> indentation of the batch.  heated is false when the result is the
    !> isothermal model exactly.
    pure subroutine site_rates(n, slope, v, dx, shear_modulus, viscosity, &
                               heat_coef, ambient, ratio, decay, xi, decay0, &
                               heated)
        integer, intent(in) :: n
        real(dp), intent(in) :: slope(n), v, dx, shear_modulus, viscosity
        real(dp), intent(in) :: heat_coef
        logical, intent(in) :: ambient
        real(dp), intent(out) :: ratio(n), decay(n), xi(n), decay0
        logical, intent(out) :: heated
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
            heated = any(xi /= 0.0_dp) .or. any(decay /= decay0)
        else
            xi = 0.0_dp
            ratio = r0
            decay = decay0
            heated = .false.
        end if
    end subroutine site_rates

    !> Steady states for the grid d(nd) x v(nv) on one profile (the
    !> computation behind pyfric._kernels.chain_grid, whose comment
    !> describes the arguments).  Velocities whose rates are isothermal
    !> join one list of lanes for sweep_isothermal; heated ones are swept
    !> one at a time.
    subroutine steady_grid(n, z0, dx, periodic, nd, d, nv, v, shear_modulus, &
                           viscosity, heat_coef, ambient, fn, fxs, nc, s2, &
                           xisum, ximax, status)
        integer, intent(in) :: n, nd, nv
        real(dp), intent(in) :: z0(n), dx, d(nd), v(nv)
        real(dp), intent(in) :: shear_modulus, viscosity, heat_coef
        logical, intent(in) :: periodic, ambient
        real(dp), intent(out) :: fn(nd, nv), fxs(nd, nv), nc(nd, nv)
        real(dp), intent(out) :: s2(nd, nv), xisum(nd, nv), ximax(nd, nv)
        integer, intent(out) :: status
        real(dp) :: slope(n), zs(n), ss(n), ratio(n), decay(n), xi(n)
        real(dp) :: r0, decay0
        real(dp), allocatable :: ld(:), lr(:), le(:), lps(:), lpxs(:), lnc(:), ls2(:)
        integer :: order(n), iso(nv), niso, j, m
        logical :: heated

        fn = 0.0_dp
        fxs = 0.0_dp
        nc = 0.0_dp
        s2 = 0.0_dp
        xisum = 0.0_dp
        ximax = 0.0_dp
        call check_chain_args(n, nd * nv, dx, shear_modulus, viscosity, &
                              heat_coef, status)
        if (status /= 0) return
        if (ieee_support_underflow_control(dx)) &
            call ieee_set_underflow_mode(gradual=.false.)
        call forward_slopes(n, z0, dx, periodic, slope)
        call sweep_order(n, z0, periodic, order)
        zs = z0(order)
        ss = slope(order)

        niso = 0
        allocate(ld(nd * nv), lr(nd * nv), le(nd * nv))
        do j = 1, nv
            ! Only a heated velocity needs rates per site; skipping them
            ! otherwise keeps the cost of a velocity O(nd), not O(n).
            call rates_isothermal(v(j), dx, shear_modulus, viscosity, r0, decay0)
            heated = .false.
            if (heat_coef > 0.0_dp .and. v(j) > 0.0_dp) &
                call site_rates(n, ss, v(j), dx, shear_modulus, viscosity, &
                                heat_coef, ambient, ratio, decay, xi, decay0, heated)
            if (heated) then
                call sweep_lanes(n, zs, ss, periodic, nd, d, ratio, decay, xi, &
                                 decay0, fn(:, j), fxs(:, j), nc(:, j), &
                                 s2(:, j), xisum(:, j), ximax(:, j))
            else
                niso = niso + 1
                iso(niso) = j
                ld(nd * (niso - 1) + 1:nd * niso) = d
                lr(nd * (niso - 1) + 1:nd * niso) = r0
                le(nd * (niso - 1) + 1:nd * niso) = decay0
            end if
        end do
        m = nd * niso
        allocate(lps(m), lpxs(m), lnc(m), ls2(m))
        call sweep_isothermal(n, zs, ss, periodic, m, ld(1:m), lr(1:m), le(1:m), &
                              lps, lpxs, lnc, ls2)
        do j = 1, niso
            fn(:, iso(j)) = lps(nd * (j - 1) + 1:nd * j)
            fxs(:, iso(j)) = lpxs(nd * (j - 1) + 1:nd * j)
            nc(:, iso(j)) = lnc(nd * (j - 1) + 1:nd * j)
            s2(:, iso(j)) = ls2(nd * (j - 1) + 1:nd * j)
        end do
        fn = spring_constant(shear_modulus, dx) * fn
        fxs = spring_constant(shear_modulus, dx) * fxs
    end subroutine steady_grid

    !> One steady state (d, v) with the state of every site (the
    !> computation behind pyfric._kernels.chain_profile): compression w(n)
    !> (m), force f(n) (N), contact flag contact(n), xi(n) = alpha dT at
    !> contact sites (0 elsewhere), all indexed by site.
    subroutine steady_profile(n, z0, dx, periodic, d, v, shear_modulus, &
                              viscosity, heat_coef, ambient, w, f, contact, &
                              xi, status)
        integer, intent(in) :: n
        real(dp), intent(in) :: z0(n), dx, d, v, shear_modulus, viscosity
        real(dp), intent(in) :: heat_coef
        logical, intent(in) :: periodic, ambient
        real(dp), intent(out) :: w(n), f(n), xi(n)
        integer, intent(out) :: contact(n)
        integer, intent(out) :: status
        real(dp) :: slope(n), ratio(n), decay(n), xs(n), ws(n), ps(n), decay0
        integer :: order(n), cs(n)
        logical :: heated

        w = 0.0_dp
        f = 0.0_dp
        xi = 0.0_dp
        contact = 0
        call check_chain_args(n, 1, dx, shear_modulus, viscosity, heat_coef, status)
        if (status /= 0) return
        if (ieee_support_underflow_control(dx)) &
            call ieee_set_underflow_mode(gradual=.false.)
        call forward_slopes(n, z0, dx, periodic, slope)
        call sweep_order(n, z0, periodic, order)
        call site_rates(n, slope(order), v, dx, shear_modulus, viscosity, &
                        heat_coef, ambient, ratio, decay, xs, decay0, heated)
        call sweep_profile(n, z0(order), periodic, d, ratio, decay, decay0, &
                           ws, ps, cs)
        w(order) = ws
        f(order) = spring_constant(shear_modulus, dx) * ps
        contact(order) = cs
        xi(order) = xs * cs
    end subroutine steady_profile

end module pyfric_chain

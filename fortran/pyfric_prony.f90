!> Steady sliding of a generalized Maxwell (Prony) elastomer over a rigid
!> profile: docs/model.md section 8, with the chain conventions of sections
!> 3 and 6 (g = d - z0, w >= 0 the compression, material moving from site
!> i+1 to site i in one step dt = dx/v).
!>
!> The model, per site (the method of dimensionality reduction scales the
!> shear rheology by 4 dx; forces are carried here per 4 dx, in Pa m):
!>   state      compression w and arm variables u_k, tau_k du_k/dt = w - u_k
!>   force      f = G_inf w + sum_k G_k (w - u_k) + eta_p dw/dt
!>   free step  f = 0 over dt, solved exactly: x = (w, u) -> E x with
!>              E = exp(B dt) (with eta_p = 0, w = sum G_k u_k / G_tot is
!>              algebraic and E acts on u alone)
!>   contact    when g > w_free: w = g, each arm integrated exactly with w
!>              linear from w_old to g,
!>                u_k <- e_k u_k + a_k w_old + q_k g,
!>                e_k = exp(-dt/tau_k), q_k = 1 - (tau_k/dt)(1 - e_k),
!>                a_k = 1 - e_k - q_k,
!>              and f = G_inf g + sum G_k (g - u_k) + eta_p (g - w_old)/dt,
!>              clipped at 0.  With no arm this is docs/model.md section 3.
!>
!> The periodic steady state is the fixed point of one pass.  For a fixed
!> set of contact sites a pass is an affine map x_N = P x_0 + c of the
!> state x_0 with which it starts, so the fixed point solves
!> (P - I) x_0 = -(x_N - x_0).  Each lane: a pass from a guess (recording
!> the runs of contact and free sites), P - I from those runs, a Newton
!> step, another pass; repeated until the correction is below rounding
!> (STEADY_TOL).  When the contact set of the new pass equals that of the
!> one P was built from, the map is the same affine map and the step is
!> exact, so two passes suffice; otherwise P is rebuilt for the new set.
!>
!> Where the pass starts: after the deepest site i0 (largest g), as in the
!> Kelvin chain.  For G_inf > 0 that site is always in contact in the
!> steady state: contact steps are convex combinations (e + a + q = 1, all
!> >= 0) and free steps multiply by a nonnegative E whose rows sum to at
!> most 1, so every component of the steady state lies in [0, g_max]; the
!> free compression arriving at i0 is then at most rho g_max with rho < 1
!> (rho = G_sum/G_tot without a dashpot, the w row sum of E with one), so
!> g_max exceeds it.  Hence the pass ends with w = g_max and the w row of
!> P vanishes.  The solver does not rely on this: its unknown is the full
!> state (w, u), and a pass whose last site rounds to free (a dashpot so
!> stiff that G_inf dt/eta_p is below rounding) is still solved.  A liquid
!> (G_inf = 0) has no unique periodic state (the slowest combination of
!> its arms never relaxes) and is refused in Python for periodic profiles.
!>
!> Accuracy for arms much slower than a pass (tau_k >> N dt, common for a
!> fitted master curve spanning 20 decades): the fixed point of such an arm
!> is set by increments of relative size dt/tau_k per step, which would be
!> lost if P - I were formed from P.  Everything is therefore carried in
!> increment form: the tables hold E^n - I, each row accurate relative to
!> its own rate (free_increment: the exact exponential as a sum over the
!> system's modes, not scaling and squaring, whose error grows with the
!> 20-30 decades of rates of a fitted master curve); the pass accumulates
!> the residual x_N - x_0 from the per-step increments; P - I is
!> propagated as such.  The Newton system is equilibrated by rows.
!>
!> Cost and layout.  Lanes are the (d, v) cases.  Every table depends on
!> the speed only: built once per velocity and shared by its indentations.
!>   - Free runs are never stepped site by site.  Entering a free run at
!>     state x_e, the free compression after j steps is the w row of E^j
!>     applied to x_e: a table wt(j, :) per speed (j <= NTAB), so the
!>     search for the next contact is a short matrix-vector product
!>     vectorised over sites; the state is then materialised once, with
!>     the binary powers E^(2^i) - I.
!>   - A contact step costs O(M) but its arithmetic is a dependency chain
!>     through the arm state (about 14 cycles per site for one lane), so
!>     LANES lanes are stepped side by side in vector registers, as in the
!>     Kelvin kernel.  Their contact patterns differ, so the lanes are
!>     asynchronous: each slot of a block is at its own site; one vector
!>     step makes a contact step in every slot, a slot whose site is free
!>     having first run its free search alone up to its next contact site.
!>     A slot whose lane has converged takes the next lane of the speed.
!>   - P - I costs O(M^2) per contact run and O((M+1)^3) per binary piece
!>     of a free run.
!> A lane's arithmetic does not depend on its slot or on any other lane
!> (the vector step does the same operations in every slot), so the same
!> case gives the same bits alone or in any grid.
!>
!> Subnormal numbers: as in the Kelvin chain, the drivers run with
!> underflow flushed to zero where supported (the caller's mode returns
!> with them).
!>
!> Status: 0 ok, 1 bad sizes, 2 bad parameters, 3 a lane whose steady
!> state did not converge in MAX_PASSES passes (its passes entry is
!> negative; the other lanes are valid).
module pyfric_prony
    use, intrinsic :: iso_c_binding, only: c_double
    use, intrinsic :: ieee_arithmetic, only: ieee_support_underflow_control, &
                                             ieee_set_underflow_mode
    use pyfric_kinds, only: dp
    use pyfric_prony_lanes, only: LANES, MAX_ARMS, block_contact_step
    implicit none
    private

    public :: prony_steady_grid, prony_steady_profile, prony_free_step, prony_pass

    ! Free steps covered by one search table (a free run longer than this
    ! is materialised every NTAB sites and searched on).
    integer, parameter :: NTAB = 256
    ! Sites per chunk of the free-run search (four AVX-512 registers).
    integer, parameter :: CHUNK = 32
    ! Passes per lane before giving up (status 3); Newton needs 2-6.
    integer, parameter :: MAX_PASSES = 60
    ! Converged when the Newton correction is below this times g_max.
    real(dp), parameter :: STEADY_TOL = 1.0e-12_dp

    interface
        !> C99 expm1: Fortran has no intrinsic for exp(x) - 1.
        pure function c_expm1(x) bind(c, name='expm1') result(y)
            import :: c_double
            real(c_double), value, intent(in) :: x
            real(c_double) :: y
        end function c_expm1
    end interface

    !> Everything a pass needs that depends on the material and the speed
    !> only (docs/model.md section 8: "exact exponential factors").  State
    !> index 0 is w, 1..m the arms.
    type :: speed_tables
        integer :: m = 0                      ! arms
        integer :: nb = 1                     ! binary powers of E
        real(dp) :: ginf = 0.0_dp             ! G_inf (Pa)
        real(dp) :: eta_dt = 0.0_dp           ! eta_p/dt (Pa)
        real(dp) :: w1w = 0.0_dp              ! w part of the w row of E
        real(dp) :: c1 = 0.0_dp               ! w1w + sum(w1)
        real(dp), allocatable :: gk(:)        ! G_k (m)
        real(dp), allocatable :: rate(:)      ! dt/tau_k (m)
        real(dp), allocatable :: em1(:), q(:), a(:)   ! contact factors (m)
        real(dp), allocatable :: w1(:)        ! arms' part of the w row of E (m)
        real(dp), allocatable :: epow(:, :)   ! e_k**n, (m, 0:NTAB)
        real(dp), allocatable :: em1pow(:, :) ! e_k**n - 1, (m, 0:NTAB)
        real(dp), allocatable :: xp(:, :, :)  ! E**(2**i) - I, (0:m, 0:m, 0:nb-1)
        real(dp), allocatable :: wt(:, :)     ! w row of E**j, (NTAB, 0:m)
    end type speed_tables

contains

    !> exp(x) - 1 without cancellation (C99 expm1, elementwise).
    elemental real(dp) function expm1(x)
        real(dp), intent(in) :: x
        expm1 = c_expm1(x)
    end function expm1

    ! ------------------------------------------------------------------
    ! Per-speed tables
    ! ------------------------------------------------------------------

    !> q(x) = 1 - (1 - exp(-x))/x: the weight of the end value g when a
    !> Maxwell arm is driven over one step by w linear in time.  Its series
    !> below x = 0.1 (the closed form would lose digits to cancellation).
    elemental real(dp) function ramp_weight(x) result(qx)
        real(dp), intent(in) :: x
        integer :: k
        real(dp) :: c

        if (x < 0.1_dp) then
            ! sum_{k>=1} (-1)**(k+1) x**k/(k+1)!, Horner from k = 14
            ! (0.1**15/16! < 1e-28).
            qx = 0.0_dp
            do k = 14, 1, -1
                c = 1.0_dp / gamma(real(k + 2, dp))
                qx = x * (c - qx)
            end do
        else
            qx = 1.0_dp + expm1(-x) / x
        end if
    end function ramp_weight

    !> The divided difference (exp(-a) - exp(-b))/(b - a) for a, b >= 0,
    !> given d = b - a exactly (the integral of exp(-a(1-s) - b s) over
    !> [0, 1]); evaluated from the smaller exponent, without cancellation.
    elemental real(dp) function exp_divided(a, b, d) result(phi)
        real(dp), intent(in) :: a, b, d

        if (.not. abs(d) > 0.0_dp) then
            phi = exp(-a)
        else if (d > 0.0_dp) then
            phi = exp(-a) * (-expm1(-d)) / d
        else
            phi = exp(-b) * (-expm1(d)) / (-d)
        end if
    end function exp_divided

    !> One root of the secular function of the free step (see
    !> free_increment) in the interval (left, right) of the sorted rates
    !> xs, where it changes sign once, from + at left to - at right.  The
    !> root is returned relative to the nearer end, lambda = xs(kb) + sgn
    !> delta (kb = 0 means 0), so that its distance to that pole keeps full
    !> relative accuracy however close it is.  Bisection, geometric while
    !> the bracket spans more than a factor 4 (so a root 1e-200 from a pole
    !> costs 10 steps, not 660).
    pure subroutine secular_root(m, xs, c, g0, dashpot, kl, kr, right, kb, sgn, delta)
        integer, intent(in) :: m, kl, kr
        real(dp), intent(in) :: xs(m), c(m), g0, right
        logical, intent(in) :: dashpot
        integer, intent(out) :: kb
        real(dp), intent(out) :: sgn, delta
        real(dp) :: left, half, lo, hi, mid, f
        integer :: it

        left = 0.0_dp
        if (kl > 0) left = xs(kl)
        half = 0.5_dp * (right - left)
        kb = kl
        sgn = 1.0_dp
        lo = 0.0_dp
        hi = half
        if (kl == 0) then
            ! 0 is not a pole: the function is finite there, and only a
            ! liquid (G_inf = 0) has its root at 0 itself.
            if (.not. secular(0, 1.0_dp, 0.0_dp) > 0.0_dp) then
                delta = 0.0_dp
                return
            end if
        end if
        f = secular(kl, 1.0_dp, half)
        if (.not. f < 0.0_dp) then
            ! The root lies in the right half: measured from the right
            ! pole, or from the left end when there is none (the root
            ! above the largest rate, with the dashpot).
            if (kr > 0) then
                kb = kr
                sgn = -1.0_dp
            else
                lo = half
                hi = right - left
            end if
        end if
        do it = 1, 400
            if (lo > 0.0_dp .and. hi > 4.0_dp * lo) then
                mid = sqrt(lo) * sqrt(hi)
            else if (.not. lo > 0.0_dp .and. hi > 1.0e-280_dp) then
                mid = hi * 1.0e-20_dp
            else
                mid = 0.5_dp * (lo + hi)
            end if
            if (.not. (mid > lo .and. mid < hi)) exit
            ! Away from its base the function is + from the left end, -
            ! from the right pole, until the root.
            f = sgn * secular(kb, sgn, mid)
            if (f > 0.0_dp) then
                lo = mid
            else
                hi = mid
            end if
        end do
        delta = 0.5_dp * (lo + hi)

    contains

        !> The secular function at lambda = xs(k0) + s0 d (k0 = 0: lambda = d).
        pure real(dp) function secular(k0, s0, d) result(val)
            integer, intent(in) :: k0
            real(dp), intent(in) :: s0, d
            real(dp) :: base, lam, dk
            integer :: k

            base = 0.0_dp
            if (k0 > 0) base = xs(k0)
            lam = base + s0 * d
            if (dashpot) then
                val = g0 - lam
            else
                val = 1.0_dp
            end if
            do k = 1, m
                if (k == k0) then
                    dk = -s0 * d
                else
                    dk = (xs(k) - base) - s0 * d
                end if
                val = val - c(k) * xs(k) / dk
            end do
        end function secular

    end subroutine secular_root

    !> X = E - I for the free step over dt (docs/model.md section 8, free
    !> step), exact: E is the exponential of the linear system, written as
    !> a sum over its modes.  State order (w, u_1..u_m), indices 0..m;
    !> x_k = dt/tau_k.
    !>   Without the dashpot, w = b.u (b_k = G_k/G_tot) and u' = x (b.u - u):
    !>   the modes' rates lambda_l are the roots of the secular equation
    !>   1 - sum_k b_k x_k/(x_k - lambda) = 0, one between consecutive x_k,
    !>   and (Laplace transform, residues)
    !>     E_ij = delta_ij exp(-x_i)
    !>            + x_i b_j sum_l phi(x_i, lambda_l) / ((x_j - lambda_l) D_l),
    !>   D_l = sum_k b_k x_k/(x_k - lambda_l)^2, phi the divided difference
    !>   of exp(-t) (exp_divided).
    !>   With the dashpot (g0 = G_tot dt/eta_p, beta_k = G_k dt/eta_p) the
    !>   secular function is g0 - lambda - sum beta_k x_k/(x_k - lambda),
    !>   m + 1 roots, D_l = 1 + sum beta_k x_k/(x_k - lambda_l)^2, and
    !>     E_ww = sum_l exp(-lambda_l)/D_l,
    !>     E_wj = beta_j sum_l exp(-lambda_l)/((x_j - lambda_l) D_l),
    !>     E_iw = x_i sum_l phi(x_i, lambda_l)/D_l,
    !>     E_ij = delta_ij exp(-x_i) + x_i beta_j sum_l phi(x_i, lambda_l)
    !>            / ((x_j - lambda_l) D_l).
    !> Why modes and not scaling and squaring: the rates of a fitted master
    !> curve span 20 decades and more, and s squarings of a matrix of norm
    !> 2**s amplify rounding 2**s times (measured: 2e-9 for ten arms over 9
    !> decades, errors of order 1 over 26); here every term is computed to
    !> relative accuracy (the distances x_k - lambda_l from the roots'
    !> representation, see secular_root) and the result is accurate to a
    !> few ulps of 1 (checked against 120-digit arithmetic on the bundled
    !> rubber).  The increments are formed directly, row i carrying its
    !> factor x_i (or g0), and the residue sums sum_l 1/D_l = 1 and
    !> sum_l 1/((x_j - lambda_l) D_l) = 0 turn E_ww - 1 and E_wj into
    !> sums of expm1(-lambda_l): every row is accurate relative to its own
    !> rate, which the fixed point of slow arms needs.  Arms must have
    !> distinct rates (pyfric.prony_contact merges equal ones).
    pure subroutine free_increment(m, ginf, gk, rate, eta_p, dt, x1)
        integer, intent(in) :: m
        real(dp), intent(in) :: ginf, gk(m), rate(m), eta_p, dt
        real(dp), intent(out) :: x1(0:m, 0:m)
        real(dp) :: xs(m), c(m), g0, hi, sgn(m + 1), delta(m + 1), dlt(m, m + 1)
        real(dp) :: lam(m + 1), dd(m + 1), base, s
        integer :: perm(m), kb(m + 1), nr, l, k, i, j, ii, jj
        logical :: dashpot

        x1 = 0.0_dp
        lam = 0.0_dp
        dd = 1.0_dp
        dlt = 1.0_dp
        dashpot = eta_p > 0.0_dp
        if (m == 0) then
            x1(0, 0) = -1.0_dp
            if (dashpot) x1(0, 0) = expm1(-ginf * dt / eta_p)
            return
        end if
        ! Arms in increasing rate.
        perm = [(k, k = 1, m)]
        do i = 2, m
            j = i
            do while (j > 1)
                if (rate(perm(j - 1)) <= rate(perm(j))) exit
                k = perm(j)
                perm(j) = perm(j - 1)
                perm(j - 1) = k
                j = j - 1
            end do
        end do
        xs = rate(perm)
        if (dashpot) then
            g0 = (ginf + sum(gk)) * dt / eta_p
            c = gk(perm) * dt / eta_p
            nr = m + 1
        else
            g0 = 0.0_dp
            c = gk(perm) / (ginf + sum(gk))
            nr = m
        end if
        ! The roots, one per interval (x_{l-1}, x_l), x_0 = 0; with the
        ! dashpot one more above x_m (below twice the largest row sum).
        hi = 2.0_dp * max(xs(m), g0 + sum(c)) + 1.0_dp
        do l = 1, nr
            if (l <= m) then
                call secular_root(m, xs, c, g0, dashpot, l - 1, l, xs(l), kb(l), &
                                  sgn(l), delta(l))
            else
                call secular_root(m, xs, c, g0, dashpot, m, 0, hi, kb(l), sgn(l), delta(l))
            end if
            base = 0.0_dp
            if (kb(l) > 0) base = xs(kb(l))
            lam(l) = base + sgn(l) * delta(l)
            ! distances x_k - lambda_l from the root's representation
            do k = 1, m
                if (k == kb(l)) then
                    dlt(k, l) = -sgn(l) * delta(l)
                else
                    dlt(k, l) = (xs(k) - base) - sgn(l) * delta(l)
                end if
            end do
            dd(l) = sum(c * xs / dlt(:, l)**2)
            if (dashpot) dd(l) = dd(l) + 1.0_dp
        end do
        ! The increments, in sorted order, then put back in the arms' order.
        do ii = 1, m
            i = perm(ii)
            do jj = 1, m
                j = perm(jj)
                s = 0.0_dp
                do l = 1, nr
                    s = s + exp_divided(min(xs(ii), lam(l)), max(xs(ii), lam(l)), &
                                        abs(dlt(ii, l))) / (dlt(jj, l) * dd(l))
                end do
                x1(i, j) = xs(ii) * c(jj) * s
            end do
            x1(i, i) = x1(i, i) + expm1(-xs(ii))
        end do
        if (dashpot) then
            x1(0, 0) = sum(expm1(-lam(1:nr)) / dd(1:nr))
            do jj = 1, m
                x1(0, perm(jj)) = c(jj) * sum(expm1(-lam(1:nr)) / (dlt(jj, 1:nr) * dd(1:nr)))
            end do
            do ii = 1, m
                s = 0.0_dp
                do l = 1, nr
                    s = s + exp_divided(min(xs(ii), lam(l)), max(xs(ii), lam(l)), &
                                        abs(dlt(ii, l))) / dd(l)
                end do
                x1(perm(ii), 0) = xs(ii) * s
            end do
        else
            ! w after the step: b.(E u); the old w does not enter.
            x1(0, 0) = -1.0_dp
            x1(0, 1:m) = matmul(gk / (ginf + sum(gk)), x1(1:m, 1:m)) + gk / (ginf + sum(gk))
        end if
    end subroutine free_increment

    !> The tables of one speed v > 0 (v = 0: the elastic limit, every arm
    !> and the dashpot relaxed within the step).  n: sites, which sets the
    !> longest free run and so the number of binary powers.
    pure subroutine build_tables(m, ginf, gk, tau, eta_p, v, dx, n, tb)
        integer, intent(in) :: m, n
        real(dp), intent(in) :: ginf, gk(m), tau(m), eta_p, v, dx
        type(speed_tables), intent(out) :: tb
        real(dp) :: dt
        integer :: i, j, k

        tb%m = m
        tb%ginf = ginf
        tb%nb = 1
        do while (2**tb%nb <= n .and. tb%nb < 30)
            tb%nb = tb%nb + 1
        end do
        allocate(tb%gk(m), tb%rate(m), tb%em1(m), tb%q(m), tb%a(m), tb%w1(m))
        allocate(tb%epow(m, 0:NTAB), tb%em1pow(m, 0:NTAB))
        allocate(tb%xp(0:m, 0:m, 0:tb%nb - 1), tb%wt(NTAB, 0:m))
        tb%gk = gk
        if (v > 0.0_dp) then
            dt = dx / v
            tb%rate = dt / tau
            tb%em1 = expm1(-tb%rate)
            tb%q = ramp_weight(tb%rate)
            tb%eta_dt = eta_p / dt
            call free_increment(m, ginf, gk, tb%rate, eta_p, dt, tb%xp(:, :, 0))
        else
            ! dt = infinity: arms follow w exactly (u = g in contact), the
            ! free state relaxes to 0, the dashpot carries nothing.
            tb%rate = huge(1.0_dp)
            tb%em1 = -1.0_dp
            tb%q = 1.0_dp
            tb%eta_dt = 0.0_dp
            tb%xp(:, :, 0) = 0.0_dp
            do k = 0, m
                tb%xp(k, k, 0) = -1.0_dp
            end do
        end if
        ! a = 1 - e - q >= 0 with e - 1 = em1 kept accurate.
        tb%a = max(-tb%em1 - tb%q, 0.0_dp)
        ! e**j and e**j - 1 by recurrence: e**j - 1 = (e**(j-1) - 1) +
        ! e**(j-1) (e - 1) adds terms of one sign, so it keeps full
        ! relative accuracy for slow arms.
        tb%epow(:, 0) = 1.0_dp
        tb%em1pow(:, 0) = 0.0_dp
        do j = 1, NTAB
            tb%em1pow(:, j) = tb%em1pow(:, j - 1) + tb%epow(:, j - 1) * tb%em1
            tb%epow(:, j) = tb%epow(:, j - 1) * (1.0_dp + tb%em1)
        end do
        ! E**(2p) - I = 2 (E**p - I) + (E**p - I)**2: row by row relative
        ! accuracy is kept (each row is scaled by its own first factor).
        do i = 1, tb%nb - 1
            tb%xp(:, :, i) = 2.0_dp * tb%xp(:, :, i - 1) &
                + matmul(tb%xp(:, :, i - 1), tb%xp(:, :, i - 1))
        end do
        ! w row of E**j, j = 1..NTAB: (E**(j+1))_w = (E**j)_w (I + X1).
        tb%wt(1, :) = tb%xp(0, :, 0)
        tb%wt(1, 0) = tb%wt(1, 0) + 1.0_dp
        do j = 1, NTAB - 1
            tb%wt(j + 1, :) = tb%wt(j, :) + matmul(tb%wt(j, :), tb%xp(:, :, 0))
        end do
        tb%w1w = tb%wt(1, 0)
        tb%w1 = tb%wt(1, 1:m)
        tb%c1 = tb%w1w + sum(tb%w1)
    end subroutine build_tables

    !> x <- E**nsteps x with E**nsteps - I applied as binary powers, the
    !> increments added to r as well (the residual stays a sum of
    !> increments; see the module comment).
    pure subroutine free_advance(tb, nsteps, x, r)
        type(speed_tables), intent(in) :: tb
        integer, intent(in) :: nsteps
        real(dp), intent(inout) :: x(0:tb%m), r(0:tb%m)
        real(dp) :: dxv(0:tb%m), dxb(0:tb%m)
        integer :: i, left, c

        left = nsteps
        i = 0
        do while (left > 0)
            if (btest(left, 0)) then
                ! Two independent sums: a short dependency chain.
                dxv = tb%xp(:, 0, i) * x(0)
                dxb = 0.0_dp
                do c = 1, tb%m - 1, 2
                    dxv = dxv + tb%xp(:, c, i) * x(c)
                    dxb = dxb + tb%xp(:, c + 1, i) * x(c + 1)
                end do
                if (mod(tb%m, 2) == 1) dxv = dxv + tb%xp(:, tb%m, i) * x(tb%m)
                dxv = dxv + dxb
                x = x + dxv
                r = r + dxv
            end if
            left = left / 2
            i = i + 1
        end do
    end subroutine free_advance

    !> Append a run (len > 0 contact sites, < 0 free sites) to runs,
    !> merging it with the previous run of the same kind.
    pure subroutine add_run(nrun, runs, len)
        integer, intent(inout) :: nrun, runs(:)
        integer, intent(in) :: len

        if (len == 0) return
        if (nrun > 0) then
            if ((runs(nrun) > 0) .eqv. (len > 0)) then
                runs(nrun) = runs(nrun) + len
                return
            end if
        end if
        nrun = nrun + 1
        runs(nrun) = len
    end subroutine add_run

    !> A free run from state x (w, u) at site s, known to be free: searches
    !> the following sites with the table wt for the next contact site,
    !> materialises the state before it and returns s there (or n + 1 at
    !> the end of the profile).  Runs and residual are updated.  With
    !> record, the free compression of every site of the run goes to wrec.
    pure subroutine free_search(tb, n, zs, d, s, x, r, nrun, runs, record, wf_s, wrec)
        type(speed_tables), intent(in) :: tb
        integer, intent(in) :: n
        real(dp), intent(in) :: zs(n), d, wf_s
        integer, intent(inout) :: s, nrun, runs(:)
        real(dp), intent(inout) :: x(0:tb%m), r(0:tb%m), wrec(:)
        logical, intent(in) :: record
        real(dp) :: wa(CHUNK), wb(CHUNK), wf
        logical :: touch(CHUNK)
        integer :: c, j0, j1, nj, jmax, hit, nfree, m

        m = tb%m
        wf = wf_s
        do
            ! Site s is free (its free compression is wf).  The free
            ! compression j - 1 steps later is wt(j, :).x; CHUNK of them at
            ! a time, as two independent sums (a short dependency chain).
            if (record) wrec(s) = wf
            jmax = min(NTAB, n - s + 1)
            hit = 0
            do j0 = 2, jmax, CHUNK
                j1 = min(j0 + CHUNK - 1, jmax)
                nj = j1 - j0 + 1
                wa(1:nj) = tb%wt(j0:j1, 0) * x(0)
                wb(1:nj) = 0.0_dp
                do c = 1, m - 1, 2
                    wa(1:nj) = wa(1:nj) + tb%wt(j0:j1, c) * x(c)
                    wb(1:nj) = wb(1:nj) + tb%wt(j0:j1, c + 1) * x(c + 1)
                end do
                if (mod(m, 2) == 1) wa(1:nj) = wa(1:nj) + tb%wt(j0:j1, m) * x(m)
                wa(1:nj) = wa(1:nj) + wb(1:nj)
                touch(1:nj) = d - zs(s + j0 - 1:s + j1 - 1) > wa(1:nj)
                if (any(touch(1:nj))) then
                    hit = j0 - 1 + findloc(touch(1:nj), .true., dim=1)
                    if (record) wrec(s + j0 - 1:s + hit - 2) = wa(1:hit - j0)
                    exit
                end if
                if (record) wrec(s + j0 - 1:s + j1 - 1) = wa(1:nj)
            end do
            nfree = jmax
            if (hit > 0) nfree = hit - 1
            call free_advance(tb, nfree, x, r)
            call add_run(nrun, runs, -nfree)
            s = s + nfree
            if (hit > 0 .or. s > n) return
            ! NTAB free steps and no contact: test site s from the new state.
            wf = tb%w1w * x(0) + dot_product(tb%w1, x(1:m))
            if (d - zs(s) > wf) return
        end do
    end subroutine free_search

    ! ------------------------------------------------------------------
    ! The pass map's Jacobian and the Newton step
    ! ------------------------------------------------------------------

    !> Y <- Y + X (I + Y): a free run whose propagator is I + X.
    pure subroutine apply_free(ns, x, y)
        integer, intent(in) :: ns
        real(dp), intent(in) :: x(ns, ns)
        real(dp), intent(inout) :: y(ns, ns)

        y = y + x + matmul(x, y)
    end subroutine apply_free

    !> Y = P - I of one pass with the given runs (docs/model.md section 8:
    !> for fixed contact sites a pass is affine in the starting state).
    !> T = I + Y is the derivative of the state with respect to x0.
    !> A contact run of len sites: the first step takes w_old from T's w
    !> row, then w = g (w row of T zero) and each arm decays by e_k:
    !>   T_k <- e_k**len T_k + e_k**(len-1) a_k T_w.
    !> A free run of len sites: T <- E**len T, by binary powers.
    pure subroutine pass_jacobian(tb, nrun, runs, y)
        type(speed_tables), intent(in) :: tb
        integer, intent(in) :: nrun, runs(nrun)
        real(dp), intent(out) :: y(0:tb%m, 0:tb%m)
        real(dp) :: tw(0:tb%m), ep, ep1, em
        integer :: ir, len, k, m, i

        m = tb%m
        y = 0.0_dp
        do ir = 1, nrun
            len = runs(ir)
            if (len > 0) then
                tw = y(0, :)
                tw(0) = tw(0) + 1.0_dp
                do k = 1, m
                    if (len <= NTAB) then
                        ep = tb%epow(k, len)
                        ep1 = tb%epow(k, len - 1)
                        em = tb%em1pow(k, len)
                    else
                        ep = exp(-len * tb%rate(k))
                        ep1 = exp(-(len - 1) * tb%rate(k))
                        em = expm1(-len * tb%rate(k))
                    end if
                    y(k, :) = ep * y(k, :) + (ep1 * tb%a(k)) * tw
                    y(k, k) = y(k, k) + em
                end do
                y(0, :) = 0.0_dp
                y(0, 0) = -1.0_dp
            else
                len = -len
                i = 0
                do while (len > 0)
                    if (btest(len, 0)) call apply_free(m + 1, tb%xp(:, :, i), y)
                    len = len / 2
                    i = i + 1
                end do
            end if
        end do
    end subroutine pass_jacobian
    !> LU factorisation with partial pivoting of a (n, n), rows first
    !> scaled to unit maximum (the rows of P - I carry each arm's own rate,
    !> which spans as many decades as the relaxation times).  ok is false
    !> for a singular or non-finite matrix.
    pure subroutine lu_factor(n, a, rowscale, piv, ok)
        integer, intent(in) :: n
        real(dp), intent(inout) :: a(n, n)
        real(dp), intent(out) :: rowscale(n)
        integer, intent(out) :: piv(n)
        logical, intent(out) :: ok
        real(dp) :: tmp(n), big
        integer :: i, k, p

        ok = .true.
        do i = 1, n
            big = maxval(abs(a(i, :)))
            if (.not. (big > 0.0_dp .and. big <= huge(big))) then
                ok = .false.
                return
            end if
            rowscale(i) = 1.0_dp / big
            a(i, :) = a(i, :) * rowscale(i)
        end do
        do k = 1, n
            p = k - 1 + maxloc(abs(a(k:n, k)), dim=1)
            piv(k) = p
            if (.not. (abs(a(p, k)) > 0.0_dp)) then
                ok = .false.
                return
            end if
            if (p /= k) then
                tmp = a(k, :)
                a(k, :) = a(p, :)
                a(p, :) = tmp
            end if
            a(k + 1:n, k) = a(k + 1:n, k) / a(k, k)
            do i = k + 1, n
                a(i, k + 1:n) = a(i, k + 1:n) - a(i, k) * a(k, k + 1:n)
            end do
        end do
    end subroutine lu_factor

    !> Solve with the factors of lu_factor: b overwritten by a^-1 b.
    pure subroutine lu_solve(n, a, rowscale, piv, b)
        integer, intent(in) :: n, piv(n)
        real(dp), intent(in) :: a(n, n), rowscale(n)
        real(dp), intent(inout) :: b(n)
        real(dp) :: t
        integer :: i, k

        b = b * rowscale
        do k = 1, n
            if (piv(k) /= k) then
                t = b(k)
                b(k) = b(piv(k))
                b(piv(k)) = t
            end if
        end do
        do i = 2, n
            b(i) = b(i) - dot_product(a(i, 1:i - 1), b(1:i - 1))
        end do
        do i = n, 1, -1
            b(i) = (b(i) - dot_product(a(i, i + 1:n), b(i + 1:n))) / a(i, i)
        end do
    end subroutine lu_solve

    ! ------------------------------------------------------------------
    ! All lanes of one speed
    ! ------------------------------------------------------------------

    !> Steady states of the nd indentations d at one speed (tables tb), on
    !> a profile in visiting order (zs heights, ss forward slopes; the
    !> deepest site last when periodic).  Totals per lane: ps = sum f per
    !> 4 dx (Pa m), pxs = sum f*slope, nc contact sites, s2 sum of slope**2
    !> over them; passes: passes taken (negative: no convergence).
    !> Periodic: the fixed point of one pass by Newton steps on the pass
    !> map (module comment); the totals are those of the last pass, whose
    !> correction was below STEADY_TOL g_max.  Otherwise one pass of
    !> undeformed material.  With record (nd = 1), w, f per 4 dx and the
    !> contact flag of every visited site of the last pass.
    subroutine solve_speed(tb, n, zs, ss, periodic, nd, d, ps_out, pxs_out, nc_out, &
                           s2_out, passes, record, wrec, frec, crec, probe_x0, probe_r, &
                           probe_y, probe_runs)
        type(speed_tables), intent(in) :: tb
        integer, intent(in) :: n, nd
        real(dp), intent(in) :: zs(n), ss(n), d(nd)
        logical, intent(in) :: periodic, record
        real(dp), intent(out) :: ps_out(nd), pxs_out(nd), nc_out(nd), s2_out(nd)
        integer, intent(out) :: passes(nd)
        real(dp), intent(inout) :: wrec(:), frec(:)
        integer, intent(inout) :: crec(:)
        ! Probe (tests only, nd = 1): one periodic pass from probe_x0;
        ! returns its residual x_N - x_0, P - I of its runs, and the runs.
        real(dp), intent(in), optional :: probe_x0(0:tb%m)
        real(dp), intent(out), optional :: probe_r(0:tb%m), probe_y(0:tb%m, 0:tb%m)
        integer, intent(out), optional :: probe_runs(n + 1)
        ! Newton state of every lane: starting state, factors of P - I and
        ! the runs they belong to.
        real(dp) :: x0(0:tb%m, nd), jac(0:tb%m, 0:tb%m, nd), rowscale(0:tb%m, nd)
        real(dp) :: gmax(nd)
        integer :: piv(0:tb%m, nd), runs_y(n, nd), nrun_y(nd)
        ! The slots: lane, site s, pending contact run, runs so far, state
        ! (w and the arms' strains v = u - w), residual (rw, ru), totals,
        ! and wf, the free compression at site s.  Slot arrays have
        ! compile-time sizes so that the compiler knows they do not overlap.
        integer :: lane(LANES), s(LANES), crun(LANES), nrun(LANES), runs(n, LANES)
        logical :: active(LANES), attend(LANES)
        real(dp) :: w(LANES), v(LANES, MAX_ARMS), rw(LANES), ru(LANES, MAX_ARMS)
        real(dp) :: ps(LANES), pxs(LANES), nc(LANES), s2(LANES), dl(LANES)
        real(dp) :: g(LANES), sl(LANES), wf(LANES), cm(LANES), f(LANES)
        integer :: site(LANES), step(LANES), m, b, next

        m = tb%m
        ps_out = 0.0_dp
        pxs_out = 0.0_dp
        nc_out = 0.0_dp
        s2_out = 0.0_dp
        passes = 0
        w = 0.0_dp
        v = 0.0_dp
        rw = 0.0_dp
        ru = 0.0_dp
        next = 1
        do b = 1, LANES
            call load_next(b)
        end do
        do
            ! Interference at every slot's site.  Slots at the end of a
            ! pass or at a free site are attended to one by one: Newton
            ! step and next pass, or free run to the next contact site.
            site = min(s, n)
            g = merge(dl - zs(site), 0.0_dp, active)
            sl = merge(ss(site), 0.0_dp, active)
            attend = active .and. (s > n .or. .not. g > wf)
            if (any(attend)) then
                do b = 1, LANES
                    if (attend(b)) call attend_slot(b)
                end do
                if (.not. any(active)) exit
            end if
            ! Every active slot is now at a contact site: one vector step.
            cm = merge(1.0_dp, 0.0_dp, active)
            call block_contact_step(m, tb%ginf, tb%eta_dt, tb%c1, tb%em1, tb%q, tb%gk, &
                                    tb%w1, cm, g, sl, w, v, rw, ru, ps, pxs, nc, s2, f, wf)
            if (record) then
                do b = 1, LANES
                    if (active(b)) then
                        wrec(s(b)) = g(b)
                        frec(s(b)) = f(b)
                        crec(s(b)) = 1
                    end if
                end do
            end if
            step = merge(1, 0, active)
            crun = crun + step
            s = s + step
        end do

    contains

        !> Bring slot b to a contact site: end passes (Newton steps) and
        !> free runs until its site s is in contact, or retire it.
        subroutine attend_slot(b)
            integer, intent(in) :: b

            do
                if (s(b) > n) then
                    call end_pass(b)
                    if (.not. active(b)) return
                end if
                g(b) = dl(b) - zs(s(b))
                if (g(b) > wf(b)) exit
                call slot_free(b)
                if (s(b) <= n) exit
            end do
            g(b) = dl(b) - zs(s(b))
            sl(b) = ss(s(b))
        end subroutine attend_slot

        !> Give slot b the next lane of the speed, or retire it (zero
        !> state, so that the vector step leaves it unchanged).
        subroutine load_next(b)
            integer, intent(in) :: b
            integer :: l

            if (next > nd) then
                active(b) = .false.
                lane(b) = 0
                s(b) = n + 1
                w(b) = 0.0_dp
                v(b, :) = 0.0_dp
                g(b) = 0.0_dp
                sl(b) = 0.0_dp
                wf(b) = 0.0_dp
                return
            end if
            l = next
            next = next + 1
            lane(b) = l
            active(b) = .true.
            gmax(l) = d(l) - zs(n)
            x0(:, l) = 0.0_dp
            if (periodic .and. gmax(l) > 0.0_dp) then
                ! Guess: the deepest site just compressed, the arms at the
                ! mean interference.
                x0(0, l) = gmax(l)
                x0(1:m, l) = sum(max(d(l) - zs, 0.0_dp)) / n
            end if
            if (present(probe_x0)) x0(:, l) = probe_x0
            nrun_y(l) = -1
            call start_pass(b)
        end subroutine load_next

        !> Start a pass of slot b's lane from its x0 = (w, u).
        subroutine start_pass(b)
            integer, intent(in) :: b
            integer :: l

            l = lane(b)
            dl(b) = d(l)
            w(b) = x0(0, l)
            v(b, :) = 0.0_dp
            v(b, 1:m) = x0(1:m, l) - x0(0, l)
            wf(b) = tb%w1w * x0(0, l) + dot_product(tb%w1, x0(1:m, l))
            rw(b) = 0.0_dp
            ru(b, :) = 0.0_dp
            ps(b) = 0.0_dp
            pxs(b) = 0.0_dp
            nc(b) = 0.0_dp
            s2(b) = 0.0_dp
            nrun(b) = 0
            crun(b) = 0
            s(b) = 1
            if (record) then
                frec = 0.0_dp
                crec = 0
            end if
        end subroutine start_pass

        !> Slot b's site is free: its free run, to the next contact site
        !> (or the end of the pass), in the (w, u) state of the tables.
        subroutine slot_free(b)
            integer, intent(in) :: b
            real(dp) :: x(0:m), r(0:m)

            call add_run(nrun(b), runs(:, b), crun(b))
            crun(b) = 0
            x(0) = w(b)
            x(1:m) = v(b, 1:m) + w(b)
            r = 0.0_dp
            call free_search(tb, n, zs, dl(b), s(b), x, r, nrun(b), runs(:, b), &
                             record, wf(b), wrec)
            w(b) = x(0)
            v(b, 1:m) = x(1:m) - x(0)
            rw(b) = rw(b) + r(0)
            ru(b, 1:m) = ru(b, 1:m) + r(1:m)
        end subroutine slot_free

        !> Slot b has finished a pass: the Newton step for its lane, then
        !> another pass, or the lane's totals and the next lane.
        subroutine end_pass(b)
            integer, intent(in) :: b
            real(dp) :: r(0:m)
            integer :: l, nr
            logical :: same, ok

            l = lane(b)
            call add_run(nrun(b), runs(:, b), crun(b))
            crun(b) = 0
            passes(l) = passes(l) + 1
            if (present(probe_x0)) then
                probe_r(0) = rw(b)
                probe_r(1:m) = ru(b, 1:m)
                call pass_jacobian(tb, nrun(b), runs(1:nrun(b), b), probe_y)
                probe_runs = 0
                probe_runs(1) = nrun(b)
                probe_runs(2:nrun(b) + 1) = runs(1:nrun(b), b)
                call load_next(b)
                return
            end if
            if (periodic .and. gmax(l) > 0.0_dp) then
                nr = nrun(b)
                same = nr == nrun_y(l)
                if (same) same = all(runs(1:nr, b) == runs_y(1:nr, l))
                ok = .true.
                if (.not. same) then
                    ! A new contact set: the pass map of this one.
                    call pass_jacobian(tb, nr, runs(1:nr, b), jac(:, :, l))
                    call lu_factor(m + 1, jac(:, :, l), rowscale(:, l), piv(:, l), ok)
                    nrun_y(l) = nr
                    runs_y(1:nr, l) = runs(1:nr, b)
                end if
                if (ok) then
                    r(0) = -rw(b)
                    r(1:m) = -ru(b, 1:m)
                    call lu_solve(m + 1, jac(:, :, l), rowscale(:, l), piv(:, l), r)
                    if (.not. maxval(abs(r)) <= STEADY_TOL * gmax(l)) then
                        if (passes(l) < MAX_PASSES) then
                            x0(:, l) = x0(:, l) + r
                            call start_pass(b)
                            return
                        end if
                        ok = .false.
                    end if
                end if
                if (.not. ok) passes(l) = -passes(l)
            end if
            ps_out(l) = ps(b)
            pxs_out(l) = pxs(b)
            nc_out(l) = nc(b)
            s2_out(l) = s2(b)
            call load_next(b)
        end subroutine end_pass

    end subroutine solve_speed

    ! ------------------------------------------------------------------
    ! Profile order and the drivers
    ! ------------------------------------------------------------------

    !> Visiting order and forward slopes, the conventions of the Kelvin
    !> chain (docs/model.md section 3): periodic profiles are visited
    !> i0-1, ..., 1, n, ..., i0 with i0 the deepest site (smallest z0,
    !> first on ties), slopes (z0(i+1) - z0(i))/dx with z0(n+1) = z0(1);
    !> single asperities n, ..., 1 with the last slope repeated.
    pure subroutine visiting_order(n, z0, dx, periodic, order, slope)
        integer, intent(in) :: n
        real(dp), intent(in) :: z0(n), dx
        logical, intent(in) :: periodic
        integer, intent(out) :: order(n)
        real(dp), intent(out) :: slope(n)
        integer :: i, i0

        slope(1:n - 1) = (z0(2:n) - z0(1:n - 1)) / dx
        if (periodic) then
            slope(n) = (z0(1) - z0(n)) / dx
            i0 = minloc(z0, dim=1)
        else
            slope(n) = slope(n - 1)
            i0 = n + 1
        end if
        order(1:i0 - 1) = [(i, i = i0 - 1, 1, -1)]
        order(i0:n) = [(i, i = n, i0, -1)]
    end subroutine visiting_order

    !> Status 1 for bad sizes, 2 for a bad material, spacing or speed,
    !> else 0.
    pure integer function check_args(n, cases, m, dx, ginf, gk, tau, eta_p, &
                                     periodic, nv, v) result(status)
        integer, intent(in) :: n, cases, m, nv
        real(dp), intent(in) :: dx, ginf, gk(m), tau(m), eta_p, v(nv)
        logical, intent(in) :: periodic

        status = 0
        if (n < 3 .or. cases < 1 .or. m < 0 .or. m > MAX_ARMS) then
            status = 1
        else if (.not. (dx > 0.0_dp .and. ginf >= 0.0_dp .and. eta_p >= 0.0_dp &
                        .and. all(gk >= 0.0_dp) .and. all(tau > 0.0_dp) &
                        .and. all(v >= 0.0_dp))) then
            status = 2
        else if (.not. (eta_p > 0.0_dp .or. ginf + sum(gk) > 0.0_dp)) then
            status = 2
        else if (periodic .and. .not. ginf > 0.0_dp) then
            status = 2
        end if
    end function check_args

    !> Steady states for the grid d(nd) x v(nv) on one profile (the
    !> computation behind pyfric._kernels.prony_grid, whose comment
    !> describes the arguments).  Totals per case: fn = sum f (N), fxs =
    !> sum f*slope (N), nc contact sites, s2 sum of slope**2 over them,
    !> passes the passes its steady state took.
    subroutine prony_steady_grid(n, z0, dx, periodic, nd, d, nv, v, m, ginf, gk, &
                                 tau, eta_p, fn, fxs, nc, s2, passes, status)
        integer, intent(in) :: n, nd, nv, m
        real(dp), intent(in) :: z0(n), dx, d(nd), v(nv), ginf, gk(m), tau(m), eta_p
        logical, intent(in) :: periodic
        real(dp), intent(out) :: fn(nd, nv), fxs(nd, nv), nc(nd, nv), s2(nd, nv)
        integer, intent(out) :: passes(nd, nv), status
        type(speed_tables) :: tb
        real(dp) :: zs(n), ss(n), slope(n), wdum(1), fdum(1)
        integer :: order(n), cdum(1), j

        fn = 0.0_dp
        fxs = 0.0_dp
        nc = 0.0_dp
        s2 = 0.0_dp
        passes = 0
        status = check_args(n, nd * nv, m, dx, ginf, gk, tau, eta_p, periodic, nv, v)
        if (status /= 0) return
        if (ieee_support_underflow_control(dx)) &
            call ieee_set_underflow_mode(gradual=.false.)
        call visiting_order(n, z0, dx, periodic, order, slope)
        zs = z0(order)
        ss = slope(order)
        do j = 1, nv
            call build_tables(m, ginf, gk, tau, eta_p, v(j), dx, n, tb)
            call solve_speed(tb, n, zs, ss, periodic, nd, d, fn(:, j), fxs(:, j), &
                             nc(:, j), s2(:, j), passes(:, j), .false., wdum, fdum, cdum)
        end do
        if (any(passes < 0)) status = 3
        fn = 4.0_dp * dx * fn
        fxs = 4.0_dp * dx * fxs
    end subroutine prony_steady_grid

    !> One steady state (d, v) with the state of every site, indexed by
    !> site: compression w (m), force f (N), contact flag (the computation
    !> behind pyfric._kernels.prony_profile).
    subroutine prony_steady_profile(n, z0, dx, periodic, d, v, m, ginf, gk, tau, &
                                    eta_p, w, f, contact, passes, status)
        integer, intent(in) :: n, m
        real(dp), intent(in) :: z0(n), dx, d, v, ginf, gk(m), tau(m), eta_p
        logical, intent(in) :: periodic
        real(dp), intent(out) :: w(n), f(n)
        integer, intent(out) :: contact(n), passes, status
        type(speed_tables) :: tb
        real(dp) :: zs(n), ss(n), slope(n), ws(n), fs(n), tot(4)
        integer :: order(n), cs(n), np(1)

        w = 0.0_dp
        f = 0.0_dp
        contact = 0
        passes = 0
        status = check_args(n, 1, m, dx, ginf, gk, tau, eta_p, periodic, 1, [v])
        if (status /= 0) return
        if (ieee_support_underflow_control(dx)) &
            call ieee_set_underflow_mode(gradual=.false.)
        call visiting_order(n, z0, dx, periodic, order, slope)
        zs = z0(order)
        ss = slope(order)
        call build_tables(m, ginf, gk, tau, eta_p, v, dx, n, tb)
        ws = 0.0_dp
        fs = 0.0_dp
        cs = 0
        call solve_speed(tb, n, zs, ss, periodic, 1, [d], tot(1:1), tot(2:2), tot(3:3), &
                         tot(4:4), np, .true., ws, fs, cs)
        passes = np(1)
        if (passes < 0) status = 3
        w(order) = ws
        f(order) = 4.0_dp * dx * fs
        contact(order) = cs
    end subroutine prony_steady_profile

    !> E - I of the free step over dt (the computation behind
    !> pyfric._kernels.prony_free_increment, for tests): state (w, u_1..u_m).
    pure subroutine prony_free_step(m, ginf, gk, tau, eta_p, dt, x1, status)
        integer, intent(in) :: m
        real(dp), intent(in) :: ginf, gk(m), tau(m), eta_p, dt
        real(dp), intent(out) :: x1(0:m, 0:m)
        integer, intent(out) :: status

        x1 = 0.0_dp
        status = check_args(3, 1, m, 1.0_dp, ginf, gk, tau, eta_p, .false., 1, [0.0_dp])
        if (status == 0 .and. .not. dt > 0.0_dp) status = 2
        if (status /= 0) return
        call free_increment(m, ginf, gk, dt / tau, eta_p, dt, x1)
    end subroutine prony_free_step

    !> One periodic pass of one lane from the state x0 (w, u): its residual
    !> r = x_N - x_0 and P - I for its contact set (the computation behind
    !> pyfric._kernels.prony_pass_map, for tests: for fixed runs the pass
    !> is affine, so finite differences of r must equal P - I).  runs(1)
    !> is the number of runs, runs(2:) their lengths (+ contact, - free).
    subroutine prony_pass(n, z0, dx, d, v, m, ginf, gk, tau, eta_p, x0, r, y, runs, &
                          status)
        integer, intent(in) :: n, m
        real(dp), intent(in) :: z0(n), dx, d, v, ginf, gk(m), tau(m), eta_p, x0(0:m)
        real(dp), intent(out) :: r(0:m), y(0:m, 0:m)
        integer, intent(out) :: runs(n + 1), status
        type(speed_tables) :: tb
        real(dp) :: zs(n), ss(n), slope(n), tot(4), wdum(1), fdum(1)
        integer :: order(n), np(1), cdum(1)

        r = 0.0_dp
        y = 0.0_dp
        runs = 0
        status = check_args(n, 1, m, dx, ginf, gk, tau, eta_p, .true., 1, [v])
        if (status /= 0) return
        call visiting_order(n, z0, dx, .true., order, slope)
        zs = z0(order)
        ss = slope(order)
        call build_tables(m, ginf, gk, tau, eta_p, v, dx, n, tb)
        call solve_speed(tb, n, zs, ss, .true., 1, [d], tot(1:1), tot(2:2), tot(3:3), &
                         tot(4:4), np, .false., wdum, fdum, cdum, x0, r, y, runs)
    end subroutine prony_pass

end module pyfric_prony

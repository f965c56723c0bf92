!> The vector step of the Prony chain's blocks of lanes (the model and the
!> scheduler are in pyfric_prony.f90; docs/model.md section 8).  A block
!> has LANES slots, each running a pass of its own lane; the slot index is
!> the vector dimension of every loop here.
!>
!> Why a file of its own: compiled together with the scheduler, gcc 12
!> inlines this step into it and then keeps its accumulators in memory (a
!> store-to-load chain through every arm, 2.5x slower); gfortran 12 has no
!> attribute that forbids inlining, a separate translation unit does.  The
!> slot loop carries `!GCC$ unroll 1`: fully unrolled, gcc vectorises it
!> over the arms, with permutes, instead of over the slots.
module pyfric_prony_lanes
    use pyfric_kinds, only: dp
    implicit none
    private

    public :: LANES, MAX_ARMS, block_contact_step

    ! Slots of a block: two AVX-512 registers per quantity (measured with
    ! this step in a stand-alone loop, 10 arms: 8 slots 1.5x and 32 slots
    ! 1.16x slower per lane than 16).
    integer, parameter :: LANES = 16
    ! Most arms a material may have: the slot arrays of a block have this
    ! size at compile time, so the compiler knows that they do not overlap.
    integer, parameter :: MAX_ARMS = 128

contains

    !> One contact step in every slot (docs/model.md section 8).  The arms
    !> are held as strains v_k = u_k - w, in which
    !>   u' - u = (e - 1) v + q (g - w_old)          (added to the residual)
    !>   v'     = v + (u' - u) - (g - w_old),   w' = g,
    !>   f      = G_inf g + eta_p (g - w_old)/dt - sum G_k v'_k,  clipped at 0,
    !> so the force is a sum of the arms' own stresses (no cancellation
    !> between G_tot g and sum G_k u_k).  The step also returns the free
    !> compression of every slot's next site, wf = (w1w + sum w1_k) g +
    !> sum w1_k v'_k (the w row of E applied to the new state).  Slots
    !> with cm = 0 must have g = w and v = 0, which leaves them unchanged.
    !> f per 4 dx (Pa m); f, f*slope, cm and cm*slope**2 go to the totals.
    pure subroutine block_contact_step(m, ginf, eta_dt, c1, em1, q, gk, w1, cm, g, sl, &
                                       w, v, rw, ru, ps, pxs, nc, s2, f, wf)
        integer, intent(in) :: m
        real(dp), intent(in) :: ginf, eta_dt, c1, em1(m), q(m), gk(m), w1(m)
        real(dp), intent(in) :: cm(LANES), g(LANES), sl(LANES)
        real(dp), intent(inout) :: w(LANES), v(LANES, MAX_ARMS), rw(LANES)
        real(dp), intent(inout) :: ru(LANES, MAX_ARMS)
        real(dp), intent(inout) :: ps(LANES), pxs(LANES), nc(LANES), s2(LANES)
        real(dp), intent(out) :: f(LANES), wf(LANES)
        real(dp) :: gw(LANES), facc(LANES), wacc(LANES), du, em1k, qk, gkk, w1k
        integer :: k, b

        gw = g - w
        facc = 0.0_dp
        wacc = 0.0_dp
        do k = 1, m
            em1k = em1(k)
            qk = q(k)
            gkk = gk(k)
            w1k = w1(k)
            !GCC$ unroll 1
            do b = 1, LANES
                du = em1k * v(b, k) + qk * gw(b)
                ru(b, k) = ru(b, k) + du
                v(b, k) = v(b, k) + (du - gw(b))
                facc(b) = facc(b) + gkk * v(b, k)
                wacc(b) = wacc(b) + w1k * v(b, k)
            end do
        end do
        f = cm * max(ginf * g + eta_dt * gw - facc, 0.0_dp)
        wf = c1 * g + wacc
        rw = rw + gw
        w = g
        ps = ps + f
        pxs = pxs + f * sl
        nc = nc + cm
        s2 = s2 + cm * (sl * sl)
    end subroutine block_contact_step

end module pyfric_prony_lanes

!> NumPy's phase stream, drawn in Fortran (docs/model.md section 2).
!>
!> Realization r of a seed draws its phases as
!>     Generator(PCG64(child_r)).uniform(0, span, m)
!> with child_r the r-th child of the root numpy.random.SeedSequence.  This
!> module reproduces that stream bit for bit, so that a whole batch of
!> realizations is drawn in one kernel call with no Python per realization:
!>
!> * SeedSequence (O'Neill's seed_seq): the child's entropy words are the
!>   root's (its run entropy zero-padded to the pool size, then its spawn
!>   key) followed by the words of r.  They are hashed into a pool of
!>   pool_size 32-bit words ("mix_entropy"), and generate_state(4, uint64)
!>   hashes the pool into 8 words.  The root's part is the same for every
!>   child, so it is mixed once per call (`mix_prefix`) and each child only
!>   mixes the one or two words of r into a copy (`child_state`).
!> * PCG64 (PCG XSL RR 128/64): a 128-bit LCG, state <- M*state + inc mod
!>   2**128, with inc = 2*seq + 1 and state seeded as NumPy seeds it; each
!>   draw steps first, then outputs rotr64(hi xor lo, hi >> 58).
!> * uniform: u = (x >> 11) * 2**-53, theta = 0 + span*u (span = 2 pi).
!>
!> Fortran has no unsigned integers and signed overflow is undefined, so
!> no operation here may overflow:
!>
!> * 32-bit words are held in integer(int64) in [0, 2**32); a product mod
!>   2**32 is formed from two partial products of at most 48 bits.
!> * 128-bit numbers are five 26-bit limbs (the top one 24 bits) in
!>   integer(int64): a limb product is < 2**52 and a column of five of them
!>   < 2**55.  Only the bit operations that assemble the 64-bit output
!>   (shiftl, ior, ieor) may set the sign bit; they act on bit patterns,
!>   and GCC defines a signed left shift that drops bits (it documents that
!>   it does not use the latitude C gives it there).
!>
!> The stream is advanced NLANE draws at a time: lane j holds the state of
!> draw b*NLANE + j, and one multiply-add by (M**NLANE, inc*(1 + M + ... +
!> M**(NLANE-1))) moves every lane NLANE draws on.  The lanes are
!> independent, so the loop over them vectorises; the draws are the same
!> as one step at a time.
module pyfric_random
    use pyfric_kinds, only: dp, i8
    implicit none
    private
    public :: NLANE, pcg_jump, make_jump, mix_prefix, child_state, pcg_seed, pcg_uniform

    !> Lanes of the multi-step loop (a multiple of 8: whole AVX-512 vectors).
    integer, parameter :: NLANE = 32

    integer(i8), parameter :: MASK16 = 65535_i8
    integer(i8), parameter :: MASK32 = 4294967295_i8
    integer(i8), parameter :: TWO32 = 4294967296_i8
    integer(i8), parameter :: MASK26 = 67108863_i8
    integer(i8), parameter :: MASK24 = 16777215_i8

    ! SeedSequence's hash constants (numpy/random/bit_generator.pyx).
    integer(i8), parameter :: INIT_A = int(z'43b0d7e5', i8)
    integer(i8), parameter :: MULT_A = int(z'931e8875', i8)
    integer(i8), parameter :: INIT_B = int(z'8b51f9dd', i8)
    integer(i8), parameter :: MULT_B = int(z'58f38ded', i8)
    integer(i8), parameter :: MIX_MULT_L = int(z'ca01f9dd', i8)
    integer(i8), parameter :: MIX_MULT_R = int(z'4973f715', i8)

    ! PCG's 128-bit multiplier 2549297995355413924 * 2**64 + 4865540595714422341
    ! (0x2360ed051fc65da4 4385df649fccf645) as 32-bit words, lowest first.
    integer(i8), parameter :: PCG_MULT_WORDS(0:3) = [int(z'9fccf645', i8), &
        int(z'4385df64', i8), int(z'1fc65da4', i8), int(z'2360ed05', i8)]

    !> The multi-step constants: state(draw + NLANE) = a*state(draw) + c,
    !> with c = inc*g (g = 1 + M + ... + M**(NLANE-1) is the same for every
    !> stream), and the one-step multiplier m1.
    type :: pcg_jump
        integer(i8) :: m1(0:4), a(0:4), g(0:4)
    end type pcg_jump

contains

    ! ---------------------------------------------------------------------
    ! 32-bit words
    ! ---------------------------------------------------------------------

    !> a*b mod 2**32 for a, b in [0, 2**32), without overflow.
    elemental function mul32(a, b) result(c)
        integer(i8), intent(in) :: a, b
        integer(i8) :: c

        ! a*(b mod 2**16) < 2**48; a*(b div 2**16) < 2**48, of which only
        ! the low 16 bits survive the shift by 16 modulo 2**32.
        c = iand(a * iand(b, MASK16) + shiftl(iand(a * shiftr(b, 16), MASK16), 16), MASK32)
    end function mul32

    !> SeedSequence's hashmix: hashes value with the running constant hc.
    subroutine hashmix(value, hc, hashed)
        integer(i8), intent(in) :: value
        integer(i8), intent(inout) :: hc
        integer(i8), intent(out) :: hashed

        hashed = ieor(value, hc)
        hc = mul32(hc, MULT_A)
        hashed = mul32(hashed, hc)
        hashed = ieor(hashed, shiftr(hashed, 16))
    end subroutine hashmix

    !> SeedSequence's mix: (L*x - R*y) mod 2**32, then x ^= x >> 16.
    elemental function mix(x, y) result(c)
        integer(i8), intent(in) :: x, y
        integer(i8) :: c

        c = modulo(mul32(MIX_MULT_L, x) - mul32(MIX_MULT_R, y), TWO32)
        c = ieor(c, shiftr(c, 16))
    end function mix

    !> Mixes one more entropy word into every pool word (mix_entropy's last
    !> stage).
    subroutine mix_word(ps, pool, hc, word)
        integer, intent(in) :: ps
        integer(i8), intent(inout) :: pool(ps), hc
        integer(i8), intent(in) :: word
        integer(i8) :: hashed
        integer :: i

        do i = 1, ps
            call hashmix(word, hc, hashed)
            pool(i) = mix(pool(i), hashed)
        end do
    end subroutine mix_word

    !> The pool and hash constant after mixing the root's entropy words
    !> words(1:nw) (run entropy zero-padded to at least ps words, then the
    !> root's spawn key): the part common to every child.  nw >= ps.
    subroutine mix_prefix(nw, words, ps, pool, hc)
        integer, intent(in) :: nw, ps
        integer(i8), intent(in) :: words(nw)
        integer(i8), intent(out) :: pool(ps), hc
        integer(i8) :: hashed
        integer :: i, j

        hc = INIT_A
        do i = 1, ps
            call hashmix(words(i), hc, pool(i))
        end do
        ! Every word influences every other, late ones the early ones too.
        do i = 1, ps
            do j = 1, ps
                if (i /= j) then
                    call hashmix(pool(i), hc, hashed)
                    pool(j) = mix(pool(j), hashed)
                end if
            end do
        end do
        do i = ps + 1, nw
            call mix_word(ps, pool, hc, words(i))
        end do
    end subroutine mix_prefix

    !> generate_state(4, uint64) of child r, as its 8 32-bit words: the
    !> words of r (lowest first; r = 0 is one word 0) mixed into a copy of
    !> the root's pool, then hashed out.
    subroutine child_state(ps, pool0, hc0, r, state)
        integer, intent(in) :: ps
        integer(i8), intent(in) :: pool0(ps), hc0, r
        integer(i8), intent(out) :: state(0:7)
        integer(i8) :: pool(ps), hc, rest, value
        integer :: i

        pool = pool0
        hc = hc0
        rest = r
        do
            call mix_word(ps, pool, hc, iand(rest, MASK32))
            rest = shiftr(rest, 32)
            if (rest == 0) exit
        end do
        hc = INIT_B
        do i = 0, 7
            value = ieor(pool(mod(i, ps) + 1), hc)
            hc = mul32(hc, MULT_B)
            value = mul32(value, hc)
            state(i) = ieor(value, shiftr(value, 16))
        end do
    end subroutine child_state

    ! ---------------------------------------------------------------------
    ! 128-bit numbers as 26-bit limbs
    ! ---------------------------------------------------------------------

    !> The 128-bit number with 32-bit words w(0:3) (lowest first) as limbs.
    pure function limbs_of_words(w) result(x)
        integer(i8), intent(in) :: w(0:3)
        integer(i8) :: x(0:4)

        x(0) = iand(w(0), MASK26)
        x(1) = ior(shiftr(w(0), 26), shiftl(iand(w(1), int(z'fffff', i8)), 6))
        x(2) = ior(shiftr(w(1), 20), shiftl(iand(w(2), int(z'3fff', i8)), 12))
        x(3) = ior(shiftr(w(2), 14), shiftl(iand(w(3), int(z'ff', i8)), 18))
        x(4) = shiftr(w(3), 8)
    end function limbs_of_words

    !> a*x + c mod 2**128.
    pure function muladd(a, x, c) result(y)
        integer(i8), intent(in) :: a(0:4), x(0:4), c(0:4)
        integer(i8) :: y(0:4)
        integer(i8) :: col(0:4)

        col(0) = a(0) * x(0) + c(0)
        col(1) = a(0) * x(1) + a(1) * x(0) + c(1)
        col(2) = a(0) * x(2) + a(1) * x(1) + a(2) * x(0) + c(2)
        col(3) = a(0) * x(3) + a(1) * x(2) + a(2) * x(1) + a(3) * x(0) + c(3)
        col(4) = a(0) * x(4) + a(1) * x(3) + a(2) * x(2) + a(3) * x(1) + a(4) * x(0) + c(4)
        y(0) = iand(col(0), MASK26)
        col(1) = col(1) + shiftr(col(0), 26)
        y(1) = iand(col(1), MASK26)
        col(2) = col(2) + shiftr(col(1), 26)
        y(2) = iand(col(2), MASK26)
        col(3) = col(3) + shiftr(col(2), 26)
        y(3) = iand(col(3), MASK26)
        col(4) = col(4) + shiftr(col(3), 26)
        y(4) = iand(col(4), MASK24)
    end function muladd

    ! ---------------------------------------------------------------------
    ! PCG64
    ! ---------------------------------------------------------------------

    !> The one-step multiplier and the NLANE-step constants.
    function make_jump() result(jump)
        type(pcg_jump) :: jump
        integer(i8), parameter :: zero(0:4) = 0_i8, one(0:4) = [1_i8, 0_i8, 0_i8, 0_i8, 0_i8]
        integer :: i

        jump%m1 = limbs_of_words(PCG_MULT_WORDS)
        ! g = 1 + M + ... + M**(NLANE-1) by Horner; a = M**NLANE.
        jump%g = one
        jump%a = jump%m1
        do i = 2, NLANE
            jump%g = muladd(jump%g, jump%m1, one)
            jump%a = muladd(jump%a, jump%m1, zero)
        end do
    end function make_jump

    !> PCG64's state and increment seeded from generate_state's words
    !> w(0:7): initstate = (w0 | w1 << 32) << 64 | (w2 | w3 << 32), initseq
    !> likewise from w4..w7; inc = 2*initseq + 1; state = M*(inc +
    !> initstate) + inc (NumPy's two seeding steps from state 0).
    subroutine pcg_seed(jump, w, state, inc)
        type(pcg_jump), intent(in) :: jump
        integer(i8), intent(in) :: w(0:7)
        integer(i8), intent(out) :: state(0:4), inc(0:4)
        integer(i8), parameter :: two(0:4) = [2_i8, 0_i8, 0_i8, 0_i8, 0_i8]
        integer(i8) :: initstate(0:4), initseq(0:4)

        initstate = limbs_of_words([w(2), w(3), w(0), w(1)])
        initseq = limbs_of_words([w(6), w(7), w(4), w(5)])
        inc = muladd(two, initseq, [1_i8, 0_i8, 0_i8, 0_i8, 0_i8])
        state = muladd(jump%m1, muladd(inc, [1_i8, 0_i8, 0_i8, 0_i8, 0_i8], initstate), inc)
    end subroutine pcg_seed

    !> theta(k) = span * u_k, k = 1 .. m: the next m draws of the stream
    !> (state, inc) as Generator.uniform(0, span, m) makes them.  theta has
    !> room for a whole number of NLANE blocks (draws past m are made and
    !> ignored).  state is not advanced (each realization is one stream).
    subroutine pcg_uniform(jump, state, inc, span, nblock, theta)
        type(pcg_jump), intent(in) :: jump
        integer(i8), intent(in) :: state(0:4), inc(0:4)
        real(dp), intent(in) :: span
        integer, intent(in) :: nblock
        real(dp), intent(out) :: theta(NLANE, nblock)
        integer(i8) :: lane(NLANE, 0:4), x(0:4), c(0:4)
        integer(i8) :: a0, a1, a2, a3, a4, s0, s1, s2, s3, s4, hi, lo, rot
        integer(i8) :: col0, col1, col2, col3, col4
        integer :: j, b

        ! Lane j starts at the state of draw j.
        x = state
        do j = 1, NLANE
            x = muladd(jump%m1, x, inc)
            lane(j, :) = x
        end do
        c = muladd(inc, jump%g, [0_i8, 0_i8, 0_i8, 0_i8, 0_i8])
        a0 = jump%a(0)
        a1 = jump%a(1)
        a2 = jump%a(2)
        a3 = jump%a(3)
        a4 = jump%a(4)
        do b = 1, nblock
            do j = 1, NLANE
                s0 = lane(j, 0)
                s1 = lane(j, 1)
                s2 = lane(j, 2)
                s3 = lane(j, 3)
                s4 = lane(j, 4)
                ! XSL RR output of this draw's state: hi and lo are 64-bit
                ! patterns (bits 0-63 and 64-127), rot is bits 122-127.
                lo = ior(ior(s0, shiftl(s1, 26)), shiftl(s2, 52))
                hi = ior(ior(shiftr(s2, 12), shiftl(s3, 14)), shiftl(s4, 40))
                rot = shiftr(s4, 18)
                lo = ieor(hi, lo)
                ! rotate right by rot (rot = 0: both halves are lo itself)
                lo = ior(shiftr(lo, int(rot)), shiftl(lo, int(iand(64_i8 - rot, 63_i8))))
                theta(j, b) = span * (real(shiftr(lo, 11), dp) * 2.0_dp**(-53))
                ! The state NLANE draws on: muladd written out, so that the
                ! lane loop vectorises.
                col0 = a0 * s0 + c(0)
                col1 = a0 * s1 + a1 * s0 + c(1) + shiftr(col0, 26)
                col2 = a0 * s2 + a1 * s1 + a2 * s0 + c(2) + shiftr(col1, 26)
                col3 = a0 * s3 + a1 * s2 + a2 * s1 + a3 * s0 + c(3) + shiftr(col2, 26)
                col4 = a0 * s4 + a1 * s3 + a2 * s2 + a3 * s1 + a4 * s0 + c(4) &
                       + shiftr(col3, 26)
                lane(j, 0) = iand(col0, MASK26)
                lane(j, 1) = iand(col1, MASK26)
                lane(j, 2) = iand(col2, MASK26)
                lane(j, 3) = iand(col3, MASK26)
                lane(j, 4) = iand(col4, MASK24)
            end do
        end do
    end subroutine pcg_uniform

end module pyfric_random

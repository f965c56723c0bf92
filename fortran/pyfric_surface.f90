!> Random-phase profiles by inverse real FFT (docs/model.md sections 2 and 7).
!>
!> The amplitudes |B_k|, k = 1 .. n/2, come either from the paper's power
!> law (`power_law_amplitudes`: q_k**(-H-1/2), eqs 2 and 7; the strength
!> c0 drops out because those profiles are rescaled to RMS exactly h) or
!> from the caller, for any spectrum (sqrt(C1D(q_k) dq), kept physical or
!> rescaled).  The random phases are either supplied by the caller
!> (`synthesize_amplitudes`) or drawn here, realization by realization,
!> with NumPy's own stream (`synthesize_seeded`, pyfric_random), so that
!> realization r is the same in any batch.  Hermitian symmetry is implied
!> by FFTW's complex-to-real transform.
!>
!> Thread safety: FFTW's planner is not thread-safe.  The plan and its
!> buffers are module state created on first use for a size and reused;
!> the f2py wrappers hold the GIL (no `threadsafe` directive), so calls --
!> and therefore planning -- are serialised within one process.  Separate
!> processes each own their plan.
module pyfric_surface
    use, intrinsic :: iso_c_binding
    use pyfric_kinds, only: dp, i8
    use pyfric_random, only: NLANE, pcg_jump, make_jump, mix_prefix, child_state, &
                             pcg_seed, pcg_uniform
    implicit none
    private
    public :: power_law_amplitudes, synthesize_amplitudes, synthesize_seeded, draw_phases
    public :: SURF_OK, SURF_BAD_SIZE, SURF_NO_PLAN, SURF_BAD_SEED

    include 'fftw3.f03'

    integer, parameter :: SURF_OK = 0
    integer, parameter :: SURF_BAD_SIZE = 1
    integer, parameter :: SURF_NO_PLAN = 2
    integer, parameter :: SURF_BAD_SEED = 3

    ! Plans are always made with FFTW_ESTIMATE: FFTW_MEASURE picks the
    ! algorithm by timing it, so two processes (or one process re-planning)
    ! may pick different algorithms whose results differ in the last bit,
    ! and a realization would then depend on the worker that made it.
    ! ESTIMATE is deterministic for a given build; the transform is a tiny
    ! part of any sweep's cost.

    type(c_ptr), save :: plan = c_null_ptr
    type(c_ptr), save :: spec_mem = c_null_ptr, prof_mem = c_null_ptr
    integer, save :: plan_n = 0
    complex(c_double_complex), pointer, contiguous, save :: spec(:) => null()
    real(c_double), pointer, contiguous, save :: prof(:) => null()

    !> At most this many transforms, of at most GROUP_DOUBLES values in
    !> all, are finished (mean, RMS, scaling) together.
    integer, parameter :: GROUP_MAX = 8
    integer, parameter :: GROUP_DOUBLES = 2**19

    !> A 32-bit entropy word, as numpy.random.SeedSequence holds it.
    integer(i8), parameter :: MAX_WORD = 4294967295_i8

    !> Where the phases of realizations r0, r0 + 1, ... come from: the
    !> root SeedSequence's pool and hash constant after its own words, and
    !> PCG64's step constants.
    type :: phase_stream
        type(pcg_jump) :: jump
        integer(i8), allocatable :: pool(:)
        integer(i8) :: hc = 0, r0 = 0
        real(dp) :: span = 0.0_dp
    end type phase_stream

    !> Transforms waiting to be finished: raw(1:n, g), g = 1 .. ng, each
    !> column 64-byte aligned (ld a multiple of 8).
    type :: group_buffer
        type(c_ptr) :: mem = c_null_ptr
        integer :: ng = 0, ld = 0
        real(c_double), pointer, contiguous :: raw(:, :) => null()
    end type group_buffer

contains

    !> Make (or keep) the c2r plan and aligned buffers for size n.
    subroutine ensure_plan(n, status)
        integer, intent(in) :: n
        integer, intent(out) :: status
        integer(c_int) :: flags

        status = SURF_OK
        if (n == plan_n .and. c_associated(plan)) return
        call release_plan()
        spec_mem = fftw_alloc_complex(int(n / 2 + 1, c_size_t))
        prof_mem = fftw_alloc_real(int(n, c_size_t))
        if (.not. (c_associated(spec_mem) .and. c_associated(prof_mem))) then
            call release_plan()
            status = SURF_NO_PLAN
            return
        end if
        call c_f_pointer(spec_mem, spec, [n / 2 + 1])
        call c_f_pointer(prof_mem, prof, [n])
        flags = FFTW_ESTIMATE
        plan = fftw_plan_dft_c2r_1d(int(n, c_int), spec, prof, flags)
        if (.not. c_associated(plan)) then
            call release_plan()
            status = SURF_NO_PLAN
            return
        end if
        plan_n = n
    end subroutine ensure_plan

    subroutine release_plan()
        if (c_associated(plan)) call fftw_destroy_plan(plan)
        if (c_associated(spec_mem)) call fftw_free(spec_mem)
        if (c_associated(prof_mem)) call fftw_free(prof_mem)
        plan = c_null_ptr
        spec_mem = c_null_ptr
        prof_mem = c_null_ptr
        spec => null()
        prof => null()
        plan_n = 0
    end subroutine release_plan

    !> The paper's amplitudes |B_k| = k**(-H-1/2), k = 1 .. m (eqs 2, 7).
    !>
    !> q_k is proportional to k; the common factor (2 pi / L) and the
    !> strength c0 cancel in the rescaling to RMS h that self_affine asks
    !> for.  Kept exactly as it was when it lived inside the synthesis, so
    !> that self_affine gives the same bits.
    subroutine power_law_amplitudes(m, hurst, amp)
        integer, intent(in) :: m
        real(dp), intent(in) :: hurst
        real(dp), intent(out) :: amp(m)
        integer :: k

        do k = 1, m
            amp(k) = real(k, dp)**(-(hurst + 0.5_dp))
        end do
    end subroutine power_law_amplitudes

    !> The inverse transform of one realization into out(1:n), which must
    !> have the alignment of the plan's buffers (module comment).
    !>
    !> theta(k), k = 1 .. n/2, uniform in [0, 2 pi): the phases.  B_k =
    !> amp(k) exp(i theta_k); for even n the Nyquist coefficient must be
    !> real: it takes amp(n/2) with the sign of cos(theta_{n/2}) (a random
    !> sign).  B_0 = 0.
    subroutine transform_one(n, amp, phases, out)
        integer, intent(in) :: n
        real(dp), intent(in) :: amp(n / 2), phases(n / 2)
        real(c_double), intent(out) :: out(n)
        real(dp) :: re(n / 2), im(n / 2)
        integer :: k, m

        m = n / 2
        ! Separate cos and sin loops: each vectorises to glibc's SIMD
        ! libmvec (with -fno-math-errno), which a fused sincos does not;
        ! the trigonometry is most of the cost of a realization.  (The
        ! vector and scalar variants may differ in the last bit, so these
        ! loops must keep their shape for a realization to keep its bits.)
        do k = 1, m
            re(k) = amp(k) * cos(phases(k))
        end do
        do k = 1, m
            im(k) = amp(k) * sin(phases(k))
        end do
        spec(1) = (0.0_dp, 0.0_dp)
        spec(2:m + 1) = cmplx(re, im, c_double)
        if (mod(n, 2) == 0) then
            spec(m + 1) = cmplx(sign(amp(m), cos(phases(m))), 0.0_dp, c_double)
        end if
        call fftw_execute_dft_c2r(plan, spec, out)
    end subroutine transform_one

    !> z(:, g) from the transforms raw(1:n, g), g = 1 .. ng: mean removed,
    !> then (with rescale) scaled to RMS exactly rms_height (left as it is
    !> if identically 0).
    !>
    !> Each sum runs over k = 1 .. n in order, as it always has (a
    !> realization keeps its bits); the ng sums run side by side, so that
    !> their additions overlap instead of each waiting for the one before.
    subroutine finish_group(n, ng, ld, raw, rescale, rms_height, z)
        integer, intent(in) :: n, ng, ld
        real(c_double), intent(in) :: raw(ld, ng)
        logical, intent(in) :: rescale
        real(dp), intent(in) :: rms_height
        real(dp), intent(out) :: z(n, ng)
        integer, parameter :: CHUNK = 512
        real(dp) :: zsum(ng), zmean(ng), zss(ng), scale(ng), square(CHUNK, ng), dev, zrms
        integer :: k, g, nround, k0, nk

        zsum = 0.0_dp
        do k = 1, n
            do g = 1, ng
                zsum(g) = zsum(g) + raw(k, g)
            end do
        end do
        ! The mean is zero by construction (B_0 = 0); subtracting the
        ! rounding residue makes it zero to the last bit of the sum.
        zmean = zsum / real(n, dp)
        scale = 1.0_dp
        if (rescale) then
            ! sum((raw - mean)**2) rounded as gfortran has always compiled
            ! it (a realization keeps its bits): the squares of the first
            ! 4*(n/4) terms are rounded before they are added (its vector
            ! loop), the last n mod 4 are fused multiply-adds (its scalar
            ! tail, contracted as the loop below is).  The rounded squares
            ! go through a small buffer, a chunk at a time, so that the
            ! compiler cannot contract them into the sum.
            nround = 4 * (n / 4)
            zss = 0.0_dp
            do k0 = 1, nround, CHUNK
                nk = min(CHUNK, nround - k0 + 1)
                do g = 1, ng
                    square(1:nk, g) = (raw(k0:k0 + nk - 1, g) - zmean(g))**2
                end do
                do k = 1, nk
                    do g = 1, ng
                        zss(g) = zss(g) + square(k, g)
                    end do
                end do
            end do
            do k = nround + 1, n
                do g = 1, ng
                    dev = raw(k, g) - zmean(g)
                    zss(g) = zss(g) + dev * dev
                end do
            end do
            do g = 1, ng
                zrms = sqrt(zss(g) / real(n, dp))
                if (zrms > 0.0_dp) scale(g) = rms_height / zrms
            end do
        end if
        ! (x - mean) * 1 is x - mean exactly: one loop for both cases.
        do g = 1, ng
            z(:, g) = (raw(1:n, g) - zmean(g)) * scale(g)
        end do
    end subroutine finish_group

    !> nr realizations of an n-site profile with amplitudes amp(k) and
    !> given phases(k, r) (see transform_one).  z(:, r) has mean 0.  With
    !> rescale each realization is then scaled to RMS exactly rms_height
    !> (left at 0 if it is identically 0); without, the amplitudes are
    !> physical: z_j = sum over both signs of k of B_k exp(2 pi i j k / n),
    !> so mean(z**2) = 2 sum amp**2 (the Nyquist term once).
    !> status SURF_OK on success.
    subroutine synthesize_amplitudes(n, nr, amp, rescale, rms_height, phases, z, status)
        integer, intent(in) :: n, nr
        real(dp), intent(in) :: amp(n / 2)
        logical, intent(in) :: rescale
        real(dp), intent(in) :: rms_height
        real(dp), intent(in) :: phases(n / 2, nr)
        real(dp), intent(inout) :: z(n, nr)
        integer, intent(out) :: status

        call synthesize_groups(n, nr, amp, rescale, rms_height, z, status, phases=phases)
    end subroutine synthesize_amplitudes

    !> As synthesize_amplitudes, with the phases of realizations r0 ..
    !> r0 + nr - 1 drawn here: numpy's Generator(PCG64(child r)).uniform(0,
    !> span, n/2) of the root SeedSequence (pyfric_random).  words(1:nw):
    !> the root's entropy words (run entropy padded to at least ps words,
    !> then its spawn key); root_pool(ps): the root's own pool, which the
    !> words must mix to (else status SURF_BAD_SEED and nothing is drawn:
    !> the caller's words are not NumPy's).
    subroutine synthesize_seeded(n, nr, amp, rescale, rms_height, nw, words, ps, &
                                 root_pool, r0, span, z, status)
        integer, intent(in) :: n, nr, nw, ps
        real(dp), intent(in) :: amp(n / 2)
        logical, intent(in) :: rescale
        real(dp), intent(in) :: rms_height, span
        integer(i8), intent(in) :: words(nw), root_pool(ps), r0
        real(dp), intent(inout) :: z(n, nr)
        integer, intent(out) :: status
        type(phase_stream) :: stream

        call open_stream(nw, words, ps, root_pool, r0, span, stream, status)
        if (status /= SURF_OK) return
        call synthesize_groups(n, nr, amp, rescale, rms_height, z, status, stream=stream)
    end subroutine synthesize_seeded

    !> The phases alone: theta(:, j) of realization r0 + j - 1, drawn as
    !> synthesize_seeded draws them.  status SURF_BAD_SIZE, SURF_BAD_SEED.
    subroutine draw_phases(m, nr, nw, words, ps, root_pool, r0, span, theta, status)
        integer, intent(in) :: m, nr, nw, ps
        integer(i8), intent(in) :: words(nw), root_pool(ps), r0
        real(dp), intent(in) :: span
        real(dp), intent(inout) :: theta(m, nr)
        integer, intent(out) :: status
        type(phase_stream) :: stream
        real(dp), allocatable :: buf(:)
        integer :: j

        if (m < 1 .or. nr < 1) then
            status = SURF_BAD_SIZE
            return
        end if
        call open_stream(nw, words, ps, root_pool, r0, span, stream, status)
        if (status /= SURF_OK) return
        allocate(buf(NLANE * ((m + NLANE - 1) / NLANE)))
        do j = 1, nr
            call draw(stream, j, buf)
            theta(:, j) = buf(1:m)
        end do
    end subroutine draw_phases

    !> The one loop over realizations, in groups: each realization is
    !> transformed with the given phases(:, r) or with the phases drawn
    !> from stream, then each group is finished.
    subroutine synthesize_groups(n, nr, amp, rescale, rms_height, z, status, phases, stream)
        integer, intent(in) :: n, nr
        real(dp), intent(in) :: amp(n / 2)
        logical, intent(in) :: rescale
        real(dp), intent(in) :: rms_height
        real(dp), intent(inout) :: z(n, nr)
        integer, intent(out) :: status
        real(dp), intent(in), optional :: phases(n / 2, nr)
        type(phase_stream), intent(in), optional :: stream
        type(group_buffer) :: work
        real(dp), allocatable :: theta(:)
        integer :: first, g, ng

        call start(n, nr, work, status)
        if (status /= SURF_OK) return
        if (present(stream)) allocate(theta(NLANE * ((n / 2 + NLANE - 1) / NLANE)))
        do first = 0, nr - 1, work%ng
            ng = min(work%ng, nr - first)
            do g = 1, ng
                if (present(stream)) then
                    call draw(stream, first + g, theta)
                    call transform_one(n, amp, theta, work%raw(:, g))
                else
                    call transform_one(n, amp, phases(:, first + g), work%raw(:, g))
                end if
            end do
            call finish_group(n, ng, work%ld, work%raw, rescale, rms_height, z(:, first + 1:))
        end do
        call release_group(work)
    end subroutine synthesize_groups

    !> The stream of realizations r0, r0 + 1, ... of a root SeedSequence:
    !> its pool mixed from its words and checked against NumPy's own.
    subroutine open_stream(nw, words, ps, root_pool, r0, span, stream, status)
        integer, intent(in) :: nw, ps
        integer(i8), intent(in) :: words(nw), root_pool(ps), r0
        real(dp), intent(in) :: span
        type(phase_stream), intent(out) :: stream
        integer, intent(out) :: status

        status = SURF_BAD_SEED
        if (ps < 1 .or. nw < ps .or. any(words < 0) .or. any(words > MAX_WORD)) return
        allocate(stream%pool(ps))
        call mix_prefix(nw, words, ps, stream%pool, stream%hc)
        if (any(stream%pool /= root_pool)) return
        stream%jump = make_jump()
        stream%r0 = r0
        stream%span = span
        status = SURF_OK
    end subroutine open_stream

    !> The phases of the j-th realization of the stream (child r0 + j - 1)
    !> into theta (whole blocks of NLANE draws).
    subroutine draw(stream, j, theta)
        type(phase_stream), intent(in) :: stream
        integer, intent(in) :: j
        real(dp), intent(out) :: theta(:)
        integer(i8) :: w(0:7), state(0:4), inc(0:4)

        call child_state(size(stream%pool), stream%pool, stream%hc, stream%r0 + j - 1, w)
        call pcg_seed(stream%jump, w, state, inc)
        call pcg_uniform(stream%jump, state, inc, stream%span, size(theta) / NLANE, theta)
    end subroutine draw

    !> Plan and group buffers for nr realizations of size n.
    subroutine start(n, nr, work, status)
        integer, intent(in) :: n, nr
        type(group_buffer), intent(out) :: work
        integer, intent(out) :: status

        if (n < 4 .or. nr < 1) then
            status = SURF_BAD_SIZE
            return
        end if
        call ensure_plan(n, status)
        if (status /= SURF_OK) return
        ! Up to GROUP_MAX transforms (at most about 4 MB of them) are
        ! finished together.  Each column starts on a 64-byte boundary, the
        ! alignment of the plan's own buffers, which FFTW's new-array
        ! execute requires.
        work%ng = max(1, min(GROUP_MAX, nr, GROUP_DOUBLES / n))
        work%ld = 8 * ((n + 7) / 8)
        work%mem = fftw_alloc_real(int(work%ld, c_size_t) * int(work%ng, c_size_t))
        if (.not. c_associated(work%mem)) then
            status = SURF_NO_PLAN
            return
        end if
        call c_f_pointer(work%mem, work%raw, [work%ld, work%ng])
    end subroutine start

    subroutine release_group(work)
        type(group_buffer), intent(inout) :: work

        if (c_associated(work%mem)) call fftw_free(work%mem)
        work%mem = c_null_ptr
        work%raw => null()
    end subroutine release_group

end module pyfric_surface

!> Random-phase profiles by inverse real FFT (docs/model.md sections 2 and 7).
!>
!> The amplitudes |B_k|, k = 1 .. n/2, come either from the paper's power
!> law (`power_law_amplitudes`: q_k**(-H-1/2), eqs 2 and 7; the strength
!> c0 drops out because those profiles are rescaled to RMS exactly h) or
!> from the caller, for any spectrum (sqrt(C1D(q_k) dq), kept physical or
!> rescaled).  The random phases are supplied by the caller (so the random
!> stream lives in numpy and a realization is independent of batch size);
!> Hermitian symmetry is implied by FFTW's complex-to-real transform.
!>
!> Thread safety: FFTW's planner is not thread-safe.  The plan and its
!> buffers are module state created on first use for a size and reused;
!> the f2py wrapper of `synthesize_amplitudes` holds the GIL (no `threadsafe`
!> directive), so calls -- and therefore planning -- are serialised within
!> one process.  Separate processes each own their plan.
module pyfric_surface
    use, intrinsic :: iso_c_binding
    use pyfric_kinds, only: dp
    implicit none
    private
    public :: power_law_amplitudes, synthesize_amplitudes, SURF_OK, SURF_BAD_SIZE, SURF_NO_PLAN

    include 'fftw3.f03'

    integer, parameter :: SURF_OK = 0
    integer, parameter :: SURF_BAD_SIZE = 1
    integer, parameter :: SURF_NO_PLAN = 2

    ! Plans are always made with FFTW_ESTIMATE: FFTW_MEASURE picks the
    ! algorithm by timing it, so two processes (or one process re-planning)
    ! may pick different algorithms whose results differ in the last bit,
    ! and a realization would then depend on the worker that made it.
    ! ESTIMATE is deterministic for a given build; the transform is a tiny
    ! part of any sweep's cost.

    type(c_ptr), save :: plan = c_null_ptr
    type(c_ptr), save :: spec_mem = c_null_ptr, prof_mem = c_null_ptr
    integer, save :: plan_n = 0
    complex(c_double_complex), pointer, save :: spec(:) => null()
    real(c_double), pointer, save :: prof(:) => null()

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

    !> nr realizations of an n-site profile with amplitudes amp(k).
    !>
    !> phases(k, r), k = 1 .. n/2, uniform in [0, 2 pi): theta_k of
    !> realization r.  B_k = amp(k) exp(i theta_k); for even n the Nyquist
    !> coefficient must be real: it takes amp(n/2) with the sign of
    !> cos(theta_{n/2}) (a random sign).  z(:, r) has mean 0.  With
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
        real(dp), intent(out) :: z(n, nr)
        integer, intent(out) :: status
        real(dp) :: re(n / 2), im(n / 2), zmean, zrms
        integer :: k, r, m

        z = 0.0_dp
        if (n < 4 .or. nr < 1) then
            status = SURF_BAD_SIZE
            return
        end if
        call ensure_plan(n, status)
        if (status /= SURF_OK) return

        m = n / 2
        do r = 1, nr
            ! Separate cos and sin loops: each vectorises to glibc's SIMD
            ! libmvec (with -fno-math-errno), which a fused sincos does not;
            ! the trigonometry is most of the cost of a realization.
            do k = 1, m
                re(k) = amp(k) * cos(phases(k, r))
            end do
            do k = 1, m
                im(k) = amp(k) * sin(phases(k, r))
            end do
            spec(1) = (0.0_dp, 0.0_dp)
            spec(2:m + 1) = cmplx(re, im, c_double)
            if (mod(n, 2) == 0) then
                spec(m + 1) = cmplx(sign(amp(m), cos(phases(m, r))), &
                                    0.0_dp, c_double)
            end if
            call fftw_execute_dft_c2r(plan, spec, prof)
            ! The mean is zero by construction (B_0 = 0); subtracting the
            ! rounding residue makes it zero to the last bit of the sum.
            zmean = sum(prof) / real(n, dp)
            z(:, r) = prof - zmean
            if (rescale) then
                zrms = sqrt(sum(z(:, r)**2) / real(n, dp))
                if (zrms > 0.0_dp) then
                    z(:, r) = z(:, r) * (rms_height / zrms)
                end if
            end if
        end do
    end subroutine synthesize_amplitudes

end module pyfric_surface

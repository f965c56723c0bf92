!> Self-affine random profiles by inverse real FFT (docs/model.md section 2).
!>
!> Amplitudes |B_k| = q_k**(-H-1/2) for k = 1 .. n/2 (eq 2, 7; the strength
!> c0 drops out because every realization is rescaled to RMS exactly h),
!> random phases supplied by the caller (so the random stream lives in
!> numpy and a realization is independent of batch size), Hermitian
!> symmetry implied by FFTW's complex-to-real transform.
!>
!> Thread safety: FFTW's planner is not thread-safe.  The plan and its
!> buffers are module state created on first use for a size and reused;
!> the f2py wrapper of `synthesize` holds the GIL (no `threadsafe`
!> directive), so calls -- and therefore planning -- are serialised within
!> one process.  Separate processes each own their plan.
module pyfric_surface
    use, intrinsic :: iso_c_binding
    use pyfric_kinds, only: dp
    implicit none
    private
    public :: synthesize, SURF_OK, SURF_BAD_SIZE, SURF_NO_PLAN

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

    !> nr realizations of an n-site profile with RMS exactly rms_height.
    !>
    !> phases(k, r), k = 1 .. n/2, uniform in [0, 2 pi): theta_k of
    !> realization r.  For even n the Nyquist coefficient must be real; it
    !> takes the amplitude with the sign of cos(theta_{n/2}) (a random sign).
    !> z(:, r) has mean 0 and RMS rms_height; status SURF_OK on success.
    subroutine synthesize(n, nr, hurst, rms_height, phases, z, status)
        integer, intent(in) :: n, nr
        real(dp), intent(in) :: hurst, rms_height
        real(dp), intent(in) :: phases(n / 2, nr)
        real(dp), intent(out) :: z(n, nr)
        integer, intent(out) :: status
        real(dp) :: amp(n / 2), re(n / 2), im(n / 2), zmean, zrms
        integer :: k, r, m

        z = 0.0_dp
        if (n < 4 .or. nr < 1) then
            status = SURF_BAD_SIZE
            return
        end if
        call ensure_plan(n, status)
        if (status /= SURF_OK) return

        m = n / 2
        ! q_k is proportional to k; the common factor (2 pi / L) cancels in
        ! the rescaling to RMS h, so k**(-H-1/2) is the amplitude.
        do k = 1, m
            amp(k) = real(k, dp)**(-(hurst + 0.5_dp))
        end do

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
            zrms = sqrt(sum(z(:, r)**2) / real(n, dp))
            if (zrms > 0.0_dp) then
                z(:, r) = z(:, r) * (rms_height / zrms)
            end if
        end do
    end subroutine synthesize

end module pyfric_surface

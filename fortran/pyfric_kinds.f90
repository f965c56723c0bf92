!> Kinds shared by every pyfric kernel.
!>
!> The f2py-facing file (kernels.f90) writes `double precision` instead,
!> because f2py cannot resolve `real(dp)`; real64 is the same kind.
module pyfric_kinds
    use, intrinsic :: iso_fortran_env, only: real64, int32, int64
    implicit none
    private
    public :: dp, i4, i8

    integer, parameter :: dp = real64
    integer, parameter :: i4 = int32
    integer, parameter :: i8 = int64
end module pyfric_kinds

project(
  'pyfric',
  ['c', 'fortran'],
  version: '0.1.0',
  meson_version: '>= 1.1.0',
  default_options: [
    # release = -O3: the kernels are tight loops over sites and lanes whose
    # cost is the whole run time of a sweep; -O2 would leave the lane loops
    # un-vectorised on gfortran 12.
    'buildtype=release',
    'b_ndebug=if-release',
    'warning_level=2',
  ],
)

py = import('python').find_installation(pure: false)
py_dep = py.dependency()
fc = meson.get_compiler('fortran')

fftw = dependency('fftw3')

fortran_args = [
  # pkg-config drops -I/usr/include (a system path), but gfortran needs it
  # to find the `include 'fftw3.f03'` file, so it is passed explicitly.
  '-I' + fftw.get_variable(pkgconfig: 'includedir'),
  # Fortran never reads errno; without this flag gfortran will not call
  # glibc's vectorised cos/sin/exp/log (libmvec) in loops.
  '-fno-math-errno',
  # Position-independent code (needed for the extension) otherwise keeps
  # gcc from inlining public module procedures such as kelvin_step into
  # the lane loop (they could be interposed at load time): 4.5x slower.
  '-fno-semantic-interposition',
  # pyfric never enables floating-point traps; without this flag gcc will
  # not if-convert MERGE in the chain's lane loop (it may not evaluate both
  # operands speculatively), and the isothermal kernel runs 3.5x slower.
  '-fno-trapping-math',
  # No -ffast-math: NaN (no contact) and exact IEEE comparisons are part
  # of the results, and tests compare with NumPy to 1e-12.
]
if get_option('native_arch')
  # The lane loops of the chain kernel vectorise to the widest SIMD the
  # CPU has (AVX-512 on the development and CI machines).  Off for
  # portable builds: meson setup -Dnative_arch=false.
  # gcc caps vectors at 256 bits by default on AVX-512 parts; the lane
  # loops are long enough for full 512-bit vectors to pay.
  fortran_args += fc.get_supported_arguments(
    '-march=native', '-mprefer-vector-width=512')
endif

subdir('fortran')
subdir('pyfric')

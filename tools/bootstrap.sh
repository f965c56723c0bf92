#!/usr/bin/env bash
# Set up a machine for pyfric from nothing: Debian build packages when they
# are missing, a virtual environment, and pyfric installed into it
# (editable, so edits to fortran/ or pyfric/ rebuild on the next import).
#
# usage: tools/bootstrap.sh PYTHON VENV
set -euo pipefail
python=${1:-python3}
venv=${2:-.venv}

missing=()
command -v gfortran >/dev/null 2>&1 || missing+=(gfortran)
command -v pkg-config >/dev/null 2>&1 || missing+=(pkg-config)
if ! { command -v pkg-config >/dev/null 2>&1 && pkg-config --exists fftw3; }; then
    missing+=(libfftw3-dev)
fi
if [ ${#missing[@]} -gt 0 ]; then
    echo "bootstrap: installing Debian packages: ${missing[*]}"
    sudo=""
    [ "$(id -u)" -ne 0 ] && sudo=sudo
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}"
fi

if [ ! -x "$venv/bin/python" ]; then
    echo "bootstrap: creating virtual environment $venv"
    "$python" -m venv "$venv"
fi
export PATH="$(cd "$venv" && pwd)/bin:$PATH"
python -m pip install -q --upgrade pip
# Build requirements first: the editable install builds without isolation
# so that the import-time rebuild finds meson and ninja in this venv.
python -m pip install -q "meson-python>=0.15" "meson>=1.1" ninja "numpy>=2.0"
python -m pip install -q --no-build-isolation -e ".[test,bench]"
python -c "import pyfric; print('bootstrap: pyfric', pyfric.__version__, 'ready')"

#!/usr/bin/env bash
# Sets everything up on Debian 12 (idempotent): the system packages, a virtual environment
# in .venv, and one build tree in build/ that holds the C++ libraries, the C++ tests, the
# benchmarks, the apps and the Python module msmpy (installed into .venv). The C++ is
# compiled once, and incrementally on later runs (ccache helps after a clean).
set -euo pipefail
cd "$(dirname "$0")/.."

APT_PACKAGES=(build-essential cmake ninja-build ccache pkg-config git
  libeigen3-dev pybind11-dev libyaml-cpp-dev libhdf5-dev nlohmann-json3-dev libgtest-dev libgmock-dev libbenchmark-dev
  libtet1.5-dev libsuitesparse-dev libsimde-dev libopenblas0-serial libvisp-dev libapriltag-dev libpcl-dev python3-dev python3-venv procps
  clang-format)
missing=()
for p in "${APT_PACKAGES[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
if ((${#missing[@]})); then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO=sudo
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

PY=${PYTHON:-python3}
[ -x .venv/bin/python ] || "$PY" -m venv .venv
# shellcheck disable=SC1091
. .venv/bin/activate
python -m pip install -q --upgrade pip
python -m pip install -q -r requirements-dev.txt

echo "setup: building (C++ core, tests, benchmarks, apps, Python module) in build/"
python -m pip install -q --no-build-isolation --no-deps \
  -Cbuild-dir=build \
  -Ccmake.define.MSM_BUILD_TESTS=ON -Ccmake.define.MSM_BUILD_BENCH=ON -Ccmake.define.MSM_BUILD_APPS=ON \
  -Ccmake.define.MSM_WITH_VISP=ON -Ccmake.define.MSM_WITH_PCL=ON \
  .
# What this setup asks for must be in the build: a component that went missing (a package not
# installed, a flag turned off) fails the setup, and so CI, instead of shrinking the tests.
REQUIRED="core proxsuite cell visp pcl tetgen cholmod openmp apriltag"
python - "$REQUIRED" <<'EOF'
import sys

import msmpy

info = msmpy.build_info()
have = info[info.index("(") + 1:info.rindex(")")].split(", ")
missing = [c for c in sys.argv[1].split() if c not in have]
if missing:
    sys.exit(f"setup: the build lacks {', '.join(missing)} ({info}): install their packages and run it again")
EOF
echo "setup: done ($(python -c 'import msmpy; print(msmpy.build_info())'))"

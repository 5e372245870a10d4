#!/usr/bin/env bash
# Set up everything from scratch (idempotent) and run the demo or the tests.
#
#   bash scripts/run.sh demo   # install into .venv, then `dsrsic demo`
#   bash scripts/run.sh test   # install into .venv, then build + ctest in build/ci
#
# Environment: PYTHON (default python3) creates .venv; JOBS (default 2) build jobs.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT=$PWD

usage() { echo "usage: bash scripts/run.sh {demo|test} [extra args for demo]" >&2; exit 2; }
MODE=${1:-}
case "$MODE" in demo | test) shift ;; *) usage ;; esac

PYTHON=${PYTHON:-python3}
JOBS=${JOBS:-2}
VENV=$ROOT/.venv
VPY=$VENV/bin/python
export PIP_DISABLE_PIP_VERSION_CHECK=1

STEP_NAME=""
STEP_START=0
step() {
  step_done
  STEP_NAME=$*
  STEP_START=$SECONDS
  printf '\n==> %s\n' "$STEP_NAME"
}
step_done() {
  if [[ -n $STEP_NAME ]]; then
    printf '==> done: %s (%ds)\n' "$STEP_NAME" $((SECONDS - STEP_START))
  fi
  STEP_NAME=""
}

# --- 1. System packages (only if something is missing) ----------------------
step "system packages"
APT_PKGS=(libeigen3-dev libgtest-dev googletest cmake g++)
missing=()
if command -v dpkg-query >/dev/null 2>&1; then
  for pkg in "${APT_PKGS[@]}"; do
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" \
      || missing+=("$pkg")
  done
  if ! command -v "$PYTHON" >/dev/null 2>&1; then
    missing+=(python3 python3-venv)
  elif [[ ! -x $VPY ]] && ! "$PYTHON" -c 'import venv, ensurepip' >/dev/null 2>&1; then
    missing+=(python3-venv)
  fi
else
  echo "dpkg-query not found: not Debian/Ubuntu; assuming ${APT_PKGS[*]} are provided"
fi
if ((${#missing[@]})); then
  echo "missing: ${missing[*]}"
  if [[ $(id -u) -eq 0 ]]; then
    SUDO=()
  elif command -v sudo >/dev/null 2>&1; then
    SUDO=(sudo)
  else
    echo "error: need root or sudo to apt-get install: ${missing[*]}" >&2
    exit 1
  fi
  ${SUDO[@]+"${SUDO[@]}"} env DEBIAN_FRONTEND=noninteractive apt-get update
  ${SUDO[@]+"${SUDO[@]}"} env DEBIAN_FRONTEND=noninteractive \
    apt-get install -y --no-install-recommends "${missing[@]}"
else
  echo "all present: ${APT_PKGS[*]}"
fi

# --- 2. Virtual environment ---------------------------------------------------
step "virtual environment $VENV"
if [[ -x $VPY ]] && "$VPY" -c 'import sys' >/dev/null 2>&1; then
  echo "reusing existing venv ($("$VPY" --version))"
else
  rm -rf "$VENV"
  "$PYTHON" -m venv "$VENV"
fi
export PATH="$VENV/bin:$PATH"
"$VPY" -m pip install --upgrade pip

# --- 3. Build + test tooling, then the package itself -------------------------
step "build tooling (scikit-build-core, pybind11, cmake, ninja)"
# Mirrors [build-system].requires so the install below can skip build isolation
# (and reuse build/{wheel_tag} incrementally).
"$VPY" -m pip install "scikit-build-core>=0.11" "pybind11>=3" cmake ninja

step "pip install .[test] (compiles dsrsic_cpp._core)"
"$VPY" -m pip install --no-build-isolation ".[test]"

# --- 4. Mode ------------------------------------------------------------------
if [[ $MODE == demo ]]; then
  step "dsrsic demo"
  "$VENV/bin/dsrsic" demo "$@"
  step_done
  exit 0
fi

BUILD_DIR=$ROOT/build/ci
step "configure $BUILD_DIR"
"$VENV/bin/cmake" -S "$ROOT" -B "$BUILD_DIR" -G Ninja \
  -DCMAKE_MAKE_PROGRAM="$VENV/bin/ninja" \
  -DCMAKE_BUILD_TYPE=Release \
  -DDSRSIC_BUILD_TESTS=ON \
  -DDSRSIC_BUILD_PYTHON=OFF \
  -DPython_EXECUTABLE="$VPY"

step "build (-j$JOBS)"
"$VENV/bin/cmake" --build "$BUILD_DIR" -j "$JOBS"

step "ctest (gtests, cmake_consume, one pytest per tests/python file)"
RSS_DIR=$BUILD_DIR/pytest_rss  # tests/python/conftest.py writes one "<peak bytes> ..." line per pytest file
rm -rf "$RSS_DIR"
ctest_rc=0
"$VENV/bin/ctest" --test-dir "$BUILD_DIR" --output-on-failure --no-tests=error || ctest_rc=$?
step_done

# --- 5. Memory report: the largest peak RSS over the pytest ctests (limit 2 GiB) ---
RSS_LIMIT_MIB=2048
step "peak RSS of the pytest runs (limit $RSS_LIMIT_MIB MiB)"
rss_rc=0
if compgen -G "$RSS_DIR/*.txt" >/dev/null; then
  max_mib=0
  max_file=""
  for f in "$RSS_DIR"/*.txt; do
    read -r peak growth _ <"$f"
    mib=$((peak / 1048576))
    printf '  %-32s peak %5d MiB, largest per-test growth %5d MiB\n' "$(basename "$f" .txt)" "$mib" \
      $((growth / 1048576))
    if ((mib > max_mib)); then max_mib=$mib; max_file=$(basename "$f" .txt); fi
  done
  echo "largest pytest peak RSS: $max_mib MiB ($max_file)"
  if ((max_mib > RSS_LIMIT_MIB)); then
    echo "error: a pytest run peaked above $RSS_LIMIT_MIB MiB" >&2
    rss_rc=1
  fi
else
  echo "error: no peak-RSS records in $RSS_DIR (did the pytest ctests run?)" >&2
  rss_rc=1
fi
step_done
if ((ctest_rc != 0)); then exit "$ctest_rc"; fi
exit "$rss_rc"

#!/usr/bin/env bash
# ASan + UBSan run of the pytest suite (issue 12): builds dsrsic_cpp._core (and the core library it links)
# with -fsanitize=address,undefined into a separate build dir, stages the package there, and runs pytest
# with libasan/libubsan preloaded into the (uninstrumented) interpreter. Fails on any sanitizer report,
# also from subprocesses (fork tests): the reports are written to per-process log files, which must stay empty.
#
#   bash scripts/sanitize_pytest.sh                 # whole tests/python suite
#   bash scripts/sanitize_pytest.sh tests/python/test_fuzz.py -k grid    # pytest arguments
#
# Needs `bash scripts/run.sh test` once (the .venv with pybind11, cmake, ninja, pytest, hypothesis).
# Environment: BUILD_DIR (default build/sanitize), JOBS (default 2).
#
# ASAN_OPTIONS:
#   detect_leaks=0            CPython never frees its interned objects, type objects, module state at exit
#                             (by design), so LeakSanitizer would report thousands of "leaks" unrelated to us;
#   allocator_may_return_null=1  a huge allocation (tests of the MemoryError paths) returns NULL ->
#                             std::bad_alloc / MemoryError, as without ASan, instead of an ASan abort;
#   detect_odr_violation=0    NumPy/SciPy extension modules are not instrumented; ODR checks of their
#                             globals are meaningless here.
# UBSAN_OPTIONS: halt_on_error=1 with -fno-sanitize-recover=all: the first report ends the process.
# Not part of .ci/run (a sanitized build and run take ~15-30 minutes on two cores).
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT=$PWD
VENV=$ROOT/.venv
VPY=$VENV/bin/python
BUILD_DIR=${BUILD_DIR:-$ROOT/build/sanitize}
JOBS=${JOBS:-2}
[[ -x $VPY ]] || { echo "error: $VPY missing; run 'bash scripts/run.sh test' first" >&2; exit 1; }

SAN_FLAGS="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
"$VENV/bin/cmake" -S "$ROOT" -B "$BUILD_DIR" -G Ninja \
  -DCMAKE_MAKE_PROGRAM="$VENV/bin/ninja" \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DCMAKE_CXX_FLAGS="$SAN_FLAGS" \
  -DCMAKE_SHARED_LINKER_FLAGS="$SAN_FLAGS" \
  -DCMAKE_MODULE_LINKER_FLAGS="$SAN_FLAGS" \
  -DCMAKE_INTERPROCEDURAL_OPTIMIZATION=OFF \
  -DDSRSIC_BUILD_PYTHON=ON \
  -DDSRSIC_BUILD_TESTS=OFF \
  -DPython_EXECUTABLE="$VPY"
"$VENV/bin/cmake" --build "$BUILD_DIR" -j "$JOBS"

STAGE=$BUILD_DIR/python
LOG_DIR=$BUILD_DIR/sanitizer-logs
rm -rf "$LOG_DIR" && mkdir -p "$LOG_DIR"
CXX=${CXX:-g++}
PRELOAD="$("$CXX" -print-file-name=libasan.so) $("$CXX" -print-file-name=libubsan.so)"
for lib in $PRELOAD; do [[ -f $lib ]] || { echo "error: $lib not found" >&2; exit 1; }; done

# The staged package must be the one imported (not the .venv's installed wheel).
PYTHONPATH=$STAGE LD_PRELOAD="$PRELOAD" ASAN_OPTIONS=detect_leaks=0 "$VPY" -c 'import dsrsic_cpp, sys; sys.exit(0 if dsrsic_cpp.__file__.startswith(sys.argv[1]) else 1)' \
  "$STAGE" || { echo "error: dsrsic_cpp not imported from $STAGE" >&2; exit 1; }

set +e
env PYTHONPATH="$STAGE" LD_PRELOAD="$PRELOAD" \
  ASAN_OPTIONS="detect_leaks=0:allocator_may_return_null=1:detect_odr_violation=0:halt_on_error=1:log_path=$LOG_DIR/asan" \
  UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:log_path=$LOG_DIR/ubsan" \
  "$VPY" -m pytest -p no:cacheprovider -q "${@:-tests/python}"
status=$?
set -e

reports=$(find "$LOG_DIR" -type f -size +0 | sort)
if [[ -n $reports ]]; then
  echo "sanitizer reports:" >&2
  for f in $reports; do echo "== $f" >&2; cat "$f" >&2; done
  exit 1
fi
if ((status != 0)); then
  echo "pytest failed under the sanitizers (exit $status), no sanitizer report" >&2
  exit "$status"
fi
echo "sanitize_pytest: clean (no ASan/UBSan report; pytest passed)"

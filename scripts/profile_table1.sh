#!/usr/bin/env bash
# Where a Table-1 CPI spends its time: builds a symbol-carrying copy of dsrsic_cpp into build/profile (the
# wheel's -O3 flags plus -g, as RelWithDebInfo because pybind11 strips Release modules), runs the default estimator (10-deg
# beams, 1 thread, 8 pre-simulated CPIs in turn) in a loop and samples it with `perf record` for a few
# seconds after warm-up, then prints the share of the samples per function (self time). Shares, not
# absolute times (the sampling slows the loop), are the result.
#
#   bash scripts/profile_table1.sh [seconds (default 5)]
#
# Needs `bash scripts/run.sh test` once (the .venv) and Linux perf (`perf stat -e instructions true` tells
# whether this machine allows it).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
SECONDS_TO_SAMPLE=${1:-5}
OUT=build/profile
VPY=.venv/bin/python
[[ -x $VPY ]] || { echo "error: .venv missing; run 'bash scripts/run.sh test' first" >&2; exit 1; }
command -v perf >/dev/null || { echo "error: perf not found (Debian: linux-perf)" >&2; exit 1; }
"$VPY" -m pip install --no-build-isolation -q --no-deps --upgrade --target "$OUT/site" \
  -C install.strip=false -C cmake.build-type=RelWithDebInfo \
  -C "cmake.define.CMAKE_CXX_FLAGS_RELWITHDEBINFO=-O3 -DNDEBUG -g" \
  -C build-dir="$OUT/build" .
rm -f "$OUT/ready"
OPENBLAS_NUM_THREADS=1 "$VPY" - "$OUT" <<'PY' &
import sys, time
sys.path.insert(0, sys.argv[1] + "/site")
import numpy as np
import dsrsic_cpp as ds
from dsrsic_cpp import scenarios
ula, smp = scenarios.reference_array()
est = ds.Estimator(ula, smp, beam_spacing_deg=10, n_threads=1)
rng = np.random.default_rng(1)
cpis = [ds.simulate(ula, smp, scenarios.table1(rng=rng), seed=i) for i in range(8)]
est.estimate(cpis[0], 4)
open(sys.argv[1] + "/ready", "w").close()
t0, n = time.perf_counter(), 0
while time.perf_counter() - t0 < 60 and not __import__("os").path.exists(sys.argv[1] + "/stop"):
    est.estimate(cpis[n % 8], 4)
    n += 1
print(f"{n} estimates, {(time.perf_counter() - t0) / max(n, 1) * 1e3:.3f} ms per CPI (-O3 -g, while sampled)")
PY
PID=$!
rm -f "$OUT/stop"
while [[ ! -f $OUT/ready ]]; do sleep 0.2; done
perf record -F 2000 -g -p "$PID" -o "$OUT/perf.data" -- sleep "$SECONDS_TO_SAMPLE" 2>/dev/null >/dev/null
touch "$OUT/stop"
wait "$PID"
perf report -i "$OUT/perf.data" --no-children --sort symbol -g none 2>/dev/null | grep -v '^#' | grep '%' | head -25 \
  | cut -c1-110

"""Paper Table 2 on the Exp. 6 scenario: every registry method timed side by side in one process.

Scenario (SPEC.md "exp6", paper Sec. 4.3): M = 16, d = lambda/2 = 0.1 m, fs = 25 MHz, K = 25000 (1 ms);
a strong on-grid target (theta0 10 deg, v_r 3000 m/s, SNR 10 dB) and a weak off-grid one (5.7 deg,
1750 m/s, SNR 10 - gap dB, default gap 20 dB), omega_e = a_r = 0, random phases, noise power 1.

Coarse joint grid of the joint baselines (paper: "dtheta = 2 deg, dv_r = 400 m/s"; the box is ours):
theta0 in [-90, 90] deg step 2 (91 points), v_r in [-7000, 9000] m/s step 400 (41 points; 3000 is on it,
1750 is not), omega_e = a_r = 0: 3731 atoms. The joint methods read the uniformly decimated snapshots, as the
paper does in Exps. 6-7 (``--decimation``, default D = 25: K' = 1000, working rate 1 MHz, far above the
grid's 80 kHz Doppler band). Methods and settings:

* dsrsic       ``Estimator(ula, sampling)``: default grid and options (its own fine grid, refinement,
               automatic decimation), n_targets = 2;
* grid4d       ``Estimator(..., search="direct4d")`` on the coarse joint grid (with its refinement);
* music        full CPI and ``sub_cpi=10`` (paper Exps. 2/4), default 0.5-deg grid, 3 parabolic refinements;
* cbf          ``sub_cpi=10``; esprit full CPI;
* joint_omp    coarse joint grid, decimation D;
* joint_spice  coarse joint grid, decimation D, default stop rule (tol 1e-3 on p, at most 50 updates,
               CG to 1e-9), far fewer repeats (``--spice-repeats``): seconds per call.

Every call gets a fresh CPI (simulated outside the timer, one untimed warm-up per method); methods are
interleaved CPI by CPI. Reported: median time, ratio to D-SR-SIC's median, and per target the theta0 and
v_r errors (estimates matched to the truth by theta0 and, where both have it, v_r) over the timed CPIs.
1 thread by default (``--threads``). JSON to ``benchmarks/results/bench_methods.json``.

No acceptance threshold: this script reports (Table 2 is a measurement); it fails only if a method raises.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "experiments"))

import _common  # noqa: E402

import dsrsic_cpp as ds  # noqa: E402
from dsrsic_cpp import methods  # noqa: E402

PAPER = {"dsrsic": 0.0065, "joint_omp": 0.0006, "joint_spice": 32.0224}  # Table 2 [s]


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--repeats", type=int, default=10, help="timed CPIs per fast method (default 10)")
    p.add_argument("--spice-repeats", type=int, default=2, help="timed CPIs of Joint-SPICE (default 2)")
    p.add_argument("--decimation", type=int, default=25, help="decimation D of the joint methods (default 25)")
    p.add_argument("--gap-db", type=float, default=20.0, help="strong-to-weak power gap [dB] (default 20)")
    p.add_argument("--threads", type=int, default=1, help="n_threads of every method (default 1)")
    p.add_argument("--seed", type=int, default=2026, help="seed of np.random.default_rng (default 2026)")
    p.add_argument("--out", default=str(HERE / "results" / "bench_methods.json"))
    return p.parse_args(argv)


def coarse_grid():
    return ds.SearchGrid(ds.Grid(-90.0, 90.0, 91), ds.Grid(0.0, 0.0, 1), ds.Grid(-7000.0, 9000.0, 41),
                         ds.Grid(0.0, 0.0, 1))


def configs(ula, sampling, args):
    g = coarse_grid()
    nt = args.threads
    return [
        ("dsrsic", methods.create("dsrsic", ula, sampling, n_threads=nt)),
        ("grid4d (coarse grid)", methods.create("grid4d", ula, sampling, g, n_threads=nt)),
        ("music full CPI", methods.create("music", ula, sampling, n_threads=nt)),
        ("music sub-CPI K/10", methods.create("music", ula, sampling, sub_cpi=10, n_threads=nt)),
        ("cbf sub-CPI K/10", methods.create("cbf", ula, sampling, sub_cpi=10, n_threads=nt)),
        ("esprit full CPI", methods.create("esprit", ula, sampling)),
        (f"joint_omp (D={args.decimation})",
         methods.create("joint_omp", ula, sampling, g, decimation=args.decimation, n_threads=nt)),
        (f"joint_spice (D={args.decimation})",
         methods.create("joint_spice", ula, sampling, g, decimation=args.decimation, n_threads=nt)),
    ]


def match_errors(truth, estimates):
    """Per true target (theta0 error, v_r error) under the engine's minimum-cost matching
    (|dtheta| + |dv| / 100, v_r ignored for methods that do not estimate it; NaN when unmatched)."""
    from dsrsic_cpp.reproduce.metrics import matched_errors

    return [(e["theta0_deg"], e["v_r"]) for e in matched_errors(truth, estimates)]


def main(argv=None) -> int:
    args = parse(argv)
    _common.pin_malloc()
    ula, sampling = ds.scenarios.reference_array()
    rng = np.random.default_rng(args.seed)
    env = _common.environment(args.threads, decimation=args.decimation, gap_db=args.gap_db,
                              joint_grid="theta0 [-90, 90] x 91, v_r [-7000, 9000] x 41, omega_e = a_r = 0")
    _common.print_environment(env)
    cfgs = configs(ula, sampling, args)

    def cpi():
        ph = rng.uniform(0, 2 * np.pi, 2)
        truth = [ds.Target(10.0, 0.0, 3000.0, 0.0, ds.scenarios.amplitude_for_snr(10.0, 1.0, ph[0])),
                 ds.Target(5.7, 0.0, 1750.0, 0.0, ds.scenarios.amplitude_for_snr(10.0 - args.gap_db, 1.0, ph[1]))]
        return truth, ds.simulate(ula, sampling, truth, noise_power=1.0, seed=_common.new_seed(rng))

    times = {name: [] for name, _ in cfgs}
    errors = {name: [] for name, _ in cfgs}
    spice_runs = []  # (iterations, CG iterations, status) of the timed Joint-SPICE calls
    truth, X = cpi()
    for _, m in cfgs:  # warm-up
        m.estimate(X, 2)
    for rep in range(args.repeats):
        truth, X = cpi()
        for name, m in cfgs:
            if name.startswith("joint_spice") and rep >= args.spice_repeats:
                continue
            t0 = time.perf_counter()
            r = m.estimate(X, 2)
            times[name].append(time.perf_counter() - t0)
            errors[name].append(match_errors(truth, r.targets))
            if name.startswith("joint_spice"):
                spice_runs.append((r.iterations, r.inner_iterations, r.status))
        print(f"  CPI {rep + 1}/{args.repeats} done", flush=True)

    ref = float(np.median(times["dsrsic"]))
    print()
    print(f"{'method':<24} {'calls':>5} {'median [s]':>11} {'/ dsrsic':>10}   "
          f"{'strong |dth| / |dv| (max)':>27}   {'weak |dth| / |dv| (max)':>25}")
    rows = []
    for name, _ in cfgs:
        med = float(np.median(times[name]))
        e = np.asarray(errors[name], dtype=float)  # (calls, target, [dtheta, dv])
        cells = []
        for p in range(2):
            dth = float(np.nanmax(np.abs(e[:, p, 0]))) if np.isfinite(e[:, p, 0]).any() else math.nan
            dv = float(np.nanmax(np.abs(e[:, p, 1]))) if np.isfinite(e[:, p, 1]).any() else math.nan
            cells.append((dth, dv))
        print(f"{name:<24} {len(times[name]):>5} {med:>11.3e} {med / ref:>10.3g}   "
              f"{cells[0][0]:>12.3f} deg / {cells[0][1]:>7.1f}   {cells[1][0]:>10.3f} deg / {cells[1][1]:>7.1f}")
        rows.append({"method": name, "calls": len(times[name]), "median_s": med, "ratio_to_dsrsic": med / ref,
                     "times_s": times[name], "errors_theta_v": e.tolist()})
    spice = next(r for r in rows if r["method"].startswith("joint_spice"))
    omp = next(r for r in rows if r["method"].startswith("joint_omp"))
    print()
    print(f"Joint-SPICE / D-SR-SIC = {spice['ratio_to_dsrsic']:.3g} (paper Table 2: "
          f"{PAPER['joint_spice'] / PAPER['dsrsic']:.3g});  Joint-OMP / D-SR-SIC = {omp['ratio_to_dsrsic']:.3g} "
          f"(paper: {PAPER['joint_omp'] / PAPER['dsrsic']:.3g})")
    print("Joint-SPICE calls (updates, CG iterations, status): " + ", ".join(map(str, spice_runs)))
    _common.write_json(Path(args.out), {"environment": env, "paper_table2_s": PAPER, "results": rows,
                                        "joint_spice_runs": spice_runs})
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Paper Fig. 9: runtime versus per-dimension grid size N_g, direct 4-D search vs decomposed D-SR-SIC search.

Both searches of the compiled estimator with ``refine=False``, one target, one thread, on the reference array
(M = 16, K = 25000) with the default automatic decimation (D = 25, K' = 1000). The same N_g is used for all
four grids: theta0 Grid(-60, 60, N), omega_e Grid(-0.5, 0.5, N), v_r Grid(-8000, 8000, N),
a_r Grid(-100, 100, N). Three series:

* ``direct4d``: the exhaustive 4-D search, O(M K' N^4) (it never thins a grid);
* ``decomposed``: Steps 1-2 with the default options. Grid thinning (``max_thinning_loss_db`` = 0.01 dB)
  collapses the a_r grid of Step 1 and the omega_e grid of Step 2 to their centre point (a 1 ms CPI cannot
  resolve them, docs/algorithm.md section 3), so both coarse searches are linear in N here: there is no
  N^2 term to measure, and a fixed per-call part (the decimation front end, one pass over the 16 x 25000
  input) dominates the smaller N;
* ``decomposed literal``: Steps 1-2 with ``max_thinning_loss_db = 0`` (every grid point, as in the paper):
  O(N_b K' N_v N_a + M K' N_theta N_omega), the N^2 behaviour of the paper's Fig. 9.

The FFT evaluation of Step 1 applies only when L = lambda / (dv_r * D / fs) = 12.5 (N - 1) is an integer
>= K' (none of the default N; the column "FFT" shows the rule's prediction per point). Each timed call gets
a freshly simulated CPI (simulation outside the timer); one untimed warm-up call per point; the points are
timed round robin (one call each per round, so that load changes hit all of them alike), at least
``--repeats`` calls each and more for short points (until ``--min-time`` of timed calls, at most
``--max-calls``); medians. Log-log slopes are least-squares fits over the points with N >= ``--fit-min-4d`` /
``--fit-min-dec`` (the range where the N^4 / N^2 terms dominate the fixed per-call cost).

Acceptance (issue "Fast path"): direct 4-D slope within 4 +- 0.3; decomposed slope <= 2.3 (checked for both
decomposed series; a slope well below 2 - linear terms or fixed costs - passes and is printed as measured).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "experiments"))
import _common as C  # noqa: E402

import dsrsic_cpp as ds  # noqa: E402
from dsrsic_cpp import scenarios  # noqa: E402

#: Paper, Sec. 4 Exp. 5: at N_g = 10 the direct 4-D search takes about 45 s, D-SR-SIC about 0.35 s.
PAPER_N10 = {"direct4d_s": 45.0, "decomposed_s": 0.35}


def grid(n: int) -> ds.SearchGrid:
    return ds.SearchGrid(ds.Grid(-60.0, 60.0, n), ds.Grid(-0.5, 0.5, n), ds.Grid(-8000.0, 8000.0, n),
                         ds.Grid(-100.0, 100.0, n))


def slope(ns, ts, n_min):
    sel = [(n, t) for n, t in zip(ns, ts) if n >= n_min]
    if len(sel) < 2:
        return float("nan"), []
    x = np.log([n for n, _ in sel])
    y = np.log([t for _, t in sel])
    k, _ = np.polyfit(x, y, 1)
    return float(k), [n for n, _ in sel]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--n4d", type=int, nargs="+", default=[4, 5, 6, 8, 10, 12],
                   help="N_g of the direct 4-D search (default 4 5 6 8 10 12)")
    p.add_argument("--ndec", type=int, nargs="+", default=[10, 12, 15, 20, 30, 50, 75, 100, 150, 200],
                   help="N_g of the decomposed search (default 10 12 15 20 30 50 75 100 150 200)")
    p.add_argument("--repeats", type=int, default=5, help="minimum timed calls per point (default 5)")
    p.add_argument("--min-time", type=float, default=0.25,
                   help="time short points until their timed calls add up to this [s] (default 0.25)")
    p.add_argument("--max-calls", type=int, default=50, help="at most this many timed calls per point"
                                                             " (default 50)")
    p.add_argument("--fit-min-4d", type=int, default=6, help="fit the 4-D slope on N >= this (default 6)")
    p.add_argument("--fit-min-dec", type=int, default=75, help="fit the decomposed slope on N >= this"
                                                               " (default 75)")
    p.add_argument("--seed", type=int, default=2026, help="seed of np.random.default_rng (default 2026)")
    p.add_argument("--slope-4d", type=float, nargs=2, default=[3.7, 4.3], metavar=("LO", "HI"),
                   help="acceptance interval of the direct 4-D slope (default 3.7 4.3)")
    p.add_argument("--max-slope-dec", type=float, default=2.3, help="acceptance: decomposed slope <= this")
    p.add_argument("--malloc-default", action="store_true",
                   help="keep glibc's dynamic mmap/trim thresholds (default: pinned, _common.pin_malloc)")
    p.add_argument("--out", type=Path, default=HERE / "results" / "bench_fig9.json", help="JSON output")
    args = p.parse_args(argv)
    malloc = "glibc default (dynamic)" if args.malloc_default else C.pin_malloc()

    ula, sampling = scenarios.reference_array()
    th, w, v, a, snr = scenarios.TABLE1[0]
    rng = np.random.default_rng(args.seed)
    env = C.environment(1, malloc=malloc)
    print("bench_fig9: runtime vs N_g (paper Fig. 9), refine=False, 1 target, 1 thread, reference array"
          f" (M = 16, K = 25000), target ({th:g} deg, {w:g} 1/s, {v:g} m/s, {a:g} m/s^2, {snr:g} dB)")
    C.print_environment(env)

    series = {"direct4d": ("direct4d", {}), "decomposed": ("decomposed", {}),
              "literal": ("decomposed", {"max_thinning_loss_db": 0.0, "search_decimation": 1})}
    points = []
    for name, ns in (("direct4d", args.n4d), ("decomposed", args.ndec), ("literal", args.ndec)):
        search, extra = series[name]
        for n in ns:
            est = ds.Estimator(ula, sampling, grid(n), refine=False, search=search, n_threads=1, **extra)
            dt_work = est.decimation / sampling.fs
            L = ula.wavelength / ((16000.0 / (n - 1)) * dt_work)
            fft = (search == "decomposed" and est.options.use_fft and abs(L - round(L)) < 1e-9
                   and round(L) >= sampling.n_snapshots // est.decimation)
            points.append({"name": name, "n": n, "est": est, "extra": extra, "search": search, "fft": fft,
                           "calls": 0, "ts": []})

    def needs(pt) -> bool:
        ts = pt["ts"]
        return len(ts) < args.repeats or (sum(ts) < args.min_time and len(ts) < args.max_calls)

    # Round robin over all points, one call each per round, so that load changes hit every point alike;
    # short points get more calls (until --min-time of timed calls or --max-calls).
    meter = C.CpuMeter()
    while any(needs(pt) for pt in points):
        for pt in points:
            if not needs(pt):
                continue
            phase = float(rng.uniform(0, 2 * np.pi))
            truth = [ds.Target(th, w, v, a, scenarios.amplitude_for_snr(snr, 1.0, phase))]
            X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=C.new_seed(rng))
            with meter.section(pt["name"] if pt["calls"] > 0 else "warm-up"):
                t0 = time.perf_counter()
                pt["est"].estimate(X, n_targets=1)
                dt = time.perf_counter() - t0
            if pt["calls"] > 0:  # first call: warm-up
                pt["ts"].append(dt)
            pt["calls"] += 1
    cpu = meter.summary()
    rows = []
    for pt in points:
        est, ts = pt["est"], pt["ts"]
        rows.append({"series": pt["name"], "search": pt["search"], "options": pt["extra"], "n_g": pt["n"],
                     "decimation": est.decimation, "n_beams": len(est.beam_angles_deg),
                     "fft_step1_predicted": bool(pt["fft"]), "times_s": ts, "median_s": float(np.median(ts))})
    print("timed calls per point: " + ", ".join(
        f"{nm} {min(len(pt['ts']) for pt in points if pt['name'] == nm)}-"
        f"{max(len(pt['ts']) for pt in points if pt['name'] == nm)}" for nm in series)
          + f" (at least --repeats {args.repeats}, more for short points up to --min-time {args.min_time:g} s"
            f" or --max-calls {args.max_calls}); other processes kept "
          + ", ".join(f"{cpu[nm]['other_cores']:.2f}" for nm in series)
          + " cores busy during the timed calls of " + " / ".join(series) + " (/proc/stat)")
    print()

    med = {(r["series"], r["n_g"]): r["median_s"] for r in rows}
    fft_at = {r["n_g"] for r in rows if r["fft_step1_predicted"]}

    def local_slopes(ns, name):
        """Slope between each point and the previous one of the same series."""
        ns = sorted(ns)
        out = {ns[0]: float("nan")}
        for n0, n1 in zip(ns, ns[1:]):
            out[n1] = float(np.log(med[(name, n1)] / med[(name, n0)]) / np.log(n1 / n0))
        return out

    loc = {"direct4d": local_slopes(args.n4d, "direct4d"), "decomposed": local_slopes(args.ndec, "decomposed"),
           "literal": local_slopes(args.ndec, "literal")}
    all_n = sorted({r["n_g"] for r in rows})
    print("times are medians; 'slope' is the local log-log slope from the previous N_g of the same series;"
          " 'literal' = decomposed with max_thinning_loss_db = 0")
    hdr = (f"{'N_g':>5} | {'direct4d ms':>12} {'slope':>6} | {'decomposed ms':>13} {'slope':>6} |"
           f" {'literal ms':>11} {'slope':>6} | {'FFT':>3} | {'4d/dec':>8} {'4d/lit':>7}")
    print(hdr)
    print("-" * len(hdr))
    for n in all_n:
        cols = []
        for name, w in (("direct4d", 12), ("decomposed", 13), ("literal", 11)):
            t = med.get((name, n))
            cols.append(f"{t * 1e3:{w}.2f} {C.fmt(loc[name][n], '6.2f'):>6}" if t else f"{'-':>{w}} {'':>6}")
        t4, td, tl = med.get(("direct4d", n)), med.get(("decomposed", n)), med.get(("literal", n))
        r_d = f"{t4 / td:8.0f}" if t4 and td else f"{'':>8}"
        r_l = f"{t4 / tl:7.0f}" if t4 and tl else f"{'':>7}"
        fft = "yes" if n in fft_at else ("no" if td else "")
        print(f"{n:5d} | {cols[0]} | {cols[1]} | {cols[2]} | {fft:>3} | {r_d} {r_l}")
    k4, n4 = slope(args.n4d, [med[("direct4d", n)] for n in args.n4d], args.fit_min_4d)
    kd, nd = slope(args.ndec, [med[("decomposed", n)] for n in args.ndec], args.fit_min_dec)
    kl, nl = slope(args.ndec, [med[("literal", n)] for n in args.ndec], args.fit_min_dec)
    print(f"\nlog-log slope direct4d           : {k4:.2f} (least squares on N_g = {n4}; expected ~4)")
    print(f"log-log slope decomposed         : {kd:.2f} (least squares on N_g = {nd}; default options: a_r"
          " and omega_e thinned to one point, coarse searches linear in N_g)")
    print(f"log-log slope decomposed literal : {kl:.2f} (least squares on N_g = {nl}; every grid point:"
          " expected ~2)")
    print(f"paper at N_g = 10: direct 4-D about {PAPER_N10['direct4d_s']:g} s, D-SR-SIC about"
          f" {PAPER_N10['decomposed_s']:g} s (their implementation and machine)\n")

    checks = C.Checks()
    lo, hi = args.slope_4d
    checks.add(f"direct 4-D slope within [{lo:g}, {hi:g}]", lo <= k4 <= hi, f"{k4:.2f} on N_g = {n4}")
    checks.add(f"decomposed slope (default options) <= {args.max_slope_dec:g}", kd <= args.max_slope_dec,
               f"{kd:.2f} on N_g = {nd}")
    checks.add(f"decomposed literal slope (max_thinning_loss_db = 0) <= {args.max_slope_dec:g}",
               kl <= args.max_slope_dec, f"{kl:.2f} on N_g = {nl}")
    rc = checks.report()

    C.write_json(args.out, {
        "name": "bench_fig9",
        "args": {k: str(v_) if isinstance(v_, Path) else v_ for k, v_ in vars(args).items()},
        "environment": env, "paper_n10": PAPER_N10, "points": rows, "cpu": cpu,
        "slopes": {"direct4d": {"slope": k4, "fit_n_g": n4}, "decomposed": {"slope": kd, "fit_n_g": nd},
                   "literal": {"slope": kl, "fit_n_g": nl}},
        "checks": checks.items, "passed": checks.passed,
    })
    return rc


if __name__ == "__main__":
    sys.exit(main())

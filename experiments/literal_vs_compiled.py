"""The compiled estimator against the paper-literal NumPy oracle ``dsrsic_cpp.reference.literal``.

The literal oracle transcribes the paper's Eqs. 20-31 as written (full rate, full grids, lstsq, scipy
refinement) and shares no code with the engineered path, so agreement here links the fast path to the paper
rather than to its own transcription.

(a) Grid peaks and refined estimates, per CPI: on ``--cpis-table1`` Table-1 CPIs (multi-beam 10 deg, random
    phases, ``n_targets=4``) and ``--cpis-exp2`` Exp-2 CPIs per SNR in ``--snr`` (off-grid, broadside sum,
    ``n_targets=2``):
    * the literal oracle with ``refine=False`` and the compiled exact paper path (``PAPER``: full rate,
      every grid point, no search stream, no backfitting, no joint refinement, refinement off) report the
      same grid indices and beams for every target;
    * with refinement on both, ``|theta0_literal - theta0_compiled|`` and ``|v_r ...|`` are at most
      ``--crb-fraction`` (0.05) of the target's CRB (all four parameters unknown, at the true parameters;
      targets paired in extraction order, which the equal grid peaks fix).
(b) Statistical link, Exp. 2 off-grid at ``--snr`` (broadside sum as ``exp2_rmse.py``), ``--trials`` (50)
    seeded trials per SNR: theta0 and v_r RMSE per target of the literal oracle (refinement on), of the
    *fast path* (the default compiled estimator's stages: automatic decimation, grid thinning, the search
    stream, the Step-1 map series, with the paper's SIC, i.e. ``backfit_cycles=0, joint_refine="off"``) and
    of the default compiled estimator (the fast path plus one RELAX backfitting cycle and the joint
    refinement), on the same CPIs, estimates matched to the truth (``_common.match``). Acceptance:
    ``|RMSE_fast / RMSE_literal - 1| <= --rmse-tol`` (0.03): the engineered approximations change the paper's
    statistics by less than the tolerance (the two estimators' errors are correlated > 0.99 trial by trial,
    so 50 trials resolve the ratio to a few tenths of a percent). The ratio default / literal is printed with
    a paired bootstrap 95 % interval but is not a check: the paper's fixed-P SIC refines target 1 while
    target 2 is still in the data and never revisits it, so target 1's v_r is biased (RMSE ~2.5 m/s at every
    SNR), which backfitting removes (default / literal ~0.5 in theta0 and ~0.1 in v_r at 0 dB;
    ``experiments/backfit_effect.py``); because backfitting changes target 1's errors, 50 trials resolve that
    ratio only to ~6 % (one standard deviation), less than the tolerance. The refined exact paper path is also
    run on these CPIs and its distance to the oracle in CRB units is added to (a)'s statistics; as a
    diagnostic the exact paper path with one RELAX backfitting cycle runs too.
(c) Backfitting never worse, at a sample size that resolves 3 %: ``--large-trials`` (1000) further Exp-2 CPIs
    per SNR, default vs fast path only (milliseconds per CPI; the fast path stands in for the literal oracle,
    to which (b) ties it): acceptance ``RMSE_default / RMSE_fast <= 1 + --rmse-tol`` for theta0 and v_r of
    both targets.

Command: ``.venv/bin/python experiments/literal_vs_compiled.py [--trials 50 --large-trials 1000 --snr -20 0
--cpis-table1 3 --cpis-exp2 5 --seed 2026]``; JSON ``results/literal_vs_compiled.json``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common as C  # noqa: E402

import dsrsic_cpp as ds  # noqa: E402
from dsrsic_cpp import scenarios  # noqa: E402
from dsrsic_cpp.reference import literal  # noqa: E402

#: The compiled estimator's exact paper path (what ``profile="paper"`` means), refinement off.
PAPER = dict(profile="paper", refine=False)
#: The paper's path spelled out (what profile="paper" sets) plus one RELAX backfitting cycle, refinement on.
PAPER_PLUS_BACKFIT = dict(decimation=1, max_thinning_loss_db=0, search_decimation=1, map_series=False,
                          joint_refine="off", backfit_cycles=1, refine=True)
REPORTED = ("theta0_deg", "v_r")
#: The default estimator's stages with the paper's SIC: no backfitting, no joint refinement.
FAST_PATH = dict(backfit_cycles=0, joint_refine="off")
#: (b)'s estimators: the default compiled one, its fast path with the paper's SIC, the literal oracle, and
#: (diagnostic) the exact paper path with one backfitting cycle.
KINDS = ("default", "fast", "literal", "paper+backfit")


def _ratio_interval(e_num, e_den, rng, n_boot: int = 4000) -> list[float]:
    """Paired bootstrap 95 % interval of ``RMSE(e_num) / RMSE(e_den)`` (trials resampled together)."""
    a, b = np.asarray(e_num, dtype=float), np.asarray(e_den, dtype=float)
    idx = rng.integers(0, a.size, size=(n_boot, a.size))
    r = np.sqrt((a[idx] ** 2).mean(axis=1) / (b[idx] ** 2).mean(axis=1))
    return [float(x) for x in np.percentile(r, [2.5, 97.5])]


def compare_cpi(ula, sampling, X, truth, beam, n_targets, threads, refined_only=False):
    """Literal vs compiled exact on one CPI: grid peaks (refine off) and refined estimates in CRB units."""
    rec = {}
    if not refined_only:
        lit0 = literal.Estimator(ula, sampling, beam_spacing_deg=beam, refine=False).estimate(X, n_targets)
        cmp0 = ds.Estimator(ula, sampling, beam_spacing_deg=beam, n_threads=threads, **PAPER).estimate(X, n_targets)
        rec["grid_literal"] = [t.grid_index for t in lit0.targets]
        rec["grid_compiled"] = [t.grid_index for t in cmp0.targets]
        rec["beams_equal"] = [a.beam_theta_deg == b.beam_theta_deg for a, b in zip(lit0.targets, cmp0.targets)]
        rec["grid_equal"] = rec["grid_literal"] == rec["grid_compiled"] and all(rec["beams_equal"])
    lit = literal.Estimator(ula, sampling, beam_spacing_deg=beam).estimate(X, n_targets)
    cmp1 = ds.Estimator(ula, sampling, beam_spacing_deg=beam, n_threads=threads,
                        **(PAPER | {"refine": True})).estimate(X, n_targets)
    rec["refined_grid_equal"] = [t.grid_index for t in lit.targets] == [t.grid_index for t in cmp1.targets]
    # CRB of the true target each compiled estimate belongs to (all unknown)
    bound = ds.crb(ula, sampling, truth, noise_power=1.0)
    idx = C.match(truth, cmp1.targets)
    owner = {j: i for i, j in enumerate(idx) if j is not None}
    dist = {p: [] for p in REPORTED}
    for j, (a, b) in enumerate(zip(lit.targets, cmp1.targets)):
        i = owner.get(j)
        for p in REPORTED:
            crb = getattr(bound[i], p) if i is not None else np.nan
            dist[p].append(abs(getattr(a, p) - getattr(b, p)) / crb)
    rec["refined_distance_crb"] = dist
    rec["literal_refine_iterations"] = [t.refine_iterations for t in lit.targets]
    return rec, lit


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    C.add_common_args(p, "literal_vs_compiled", trials=50, trials_help="Exp-2 trials per SNR for (b)")
    p.add_argument("--snr", type=float, nargs="+", default=[-20.0, 0.0], help="Exp-2 SNRs [dB] (default -20 0)")
    p.add_argument("--cpis-table1", type=int, default=3, help="Table-1 CPIs for (a) (default 3)")
    p.add_argument("--cpis-exp2", type=int, default=5, help="Exp-2 CPIs per SNR for (a)'s grid peaks (default 5)")
    p.add_argument("--crb-fraction", type=float, default=0.05, help="(a) refined agreement bound [CRB]")
    p.add_argument("--rmse-tol", type=float, default=0.03, help="(b) |RMSE ratio - 1| bound (default 0.03)")
    p.add_argument("--large-trials", type=int, default=1000,
                   help="(c) Exp-2 CPIs per SNR for default vs fast path (default 1000; 0 skips (c))")
    args = p.parse_args(argv)

    ula, sampling = scenarios.reference_array(args.snapshots)
    default = ds.Estimator(ula, sampling, beam_spacing_deg=args.beam_spacing or None, n_threads=args.threads)
    fast = ds.Estimator(ula, sampling, beam_spacing_deg=args.beam_spacing or None, n_threads=args.threads,
                        **FAST_PATH)
    # diagnostic: the exact paper path plus one RELAX backfitting cycle (the paper's "useful extension")
    backfit = ds.Estimator(ula, sampling, beam_spacing_deg=args.beam_spacing or None, n_threads=args.threads,
                           **PAPER_PLUS_BACKFIT)
    env = C.environment(args.threads, literal_min_beam_gain=literal.MIN_BEAM_GAIN)
    print(f"literal oracle vs compiled, K = {args.snapshots}; exact paper path = {PAPER};"
          f" default estimator: Step 1 on {C.step1_text(default)}, D = {default.decimation}")
    C.print_environment(env)
    rng = np.random.default_rng(args.seed)
    checks = C.Checks()
    t_start = time.perf_counter()

    # (a) grid peaks and refined estimates per CPI
    cpis = []
    for c in range(args.cpis_table1):
        truth = scenarios.table1(rng=rng)
        seed = C.new_seed(rng)
        X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=seed)
        rec, _ = compare_cpi(ula, sampling, X, truth, 10.0, 4, args.threads)
        cpis.append({"scenario": "table1", "cpi": c, "sim_seed": seed} | rec)
    for snr in args.snr:
        for c in range(args.cpis_exp2):
            truth = scenarios.exp2(snr, rng=rng, offgrid=True)
            seed = C.new_seed(rng)
            X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=seed)
            rec, _ = compare_cpi(ula, sampling, X, truth, args.beam_spacing or None, 2, args.threads)
            cpis.append({"scenario": f"exp2 {snr:g} dB", "cpi": c, "sim_seed": seed} | rec)

    # (b) RMSE of the default estimator vs the literal oracle on the same Exp-2 CPIs
    per_snr, raw = [], []
    for snr in args.snr:
        err = {k: {p_: np.full((args.trials, 2), np.nan) for p_ in C.PARAMS} for k in KINDS}
        times = {k: [] for k in KINDS}
        for trial in range(args.trials):
            truth = scenarios.exp2(snr, rng=rng, offgrid=True)
            seed = C.new_seed(rng)
            X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=seed)
            C.estimate_trial(default, X, truth, 2, err["default"], trial, times["default"])
            C.estimate_trial(fast, X, truth, 2, err["fast"], trial, times["fast"])
            C.estimate_trial(backfit, X, truth, 2, err["paper+backfit"], trial, times["paper+backfit"])
            t0 = time.perf_counter()
            rec, lit = compare_cpi(ula, sampling, X, truth, args.beam_spacing or None, 2, args.threads,
                                   refined_only=True)
            times["literal"].append(time.perf_counter() - t0)
            for i, ei in enumerate(C.matched_errors(truth, lit.targets)):
                for p_ in C.PARAMS:
                    err["literal"][p_][trial, i] = ei[p_]
            cpis.append({"scenario": f"exp2 {snr:g} dB (b)", "cpi": trial, "sim_seed": seed} | rec)
            raw.append({"snr_db": snr, "trial": trial, "sim_seed": seed, "truth": C.params_record(truth)})
        row = {"snr_db": snr, "targets": [],
               "time_per_cpi_median_s": {k: float(np.median(v)) for k, v in times.items()}}
        for i in range(2):
            t = {}
            for p_ in REPORTED:
                ed, el = err["default"][p_][:, i], err["literal"][p_][:, i]
                d, lt, f = C.rmse(ed), C.rmse(el), C.rmse(err["fast"][p_][:, i])
                t[p_] = {"rmse_default": d, "rmse_literal": lt, "ratio": d / lt,
                         "rmse_fast": f, "ratio_fast": f / lt,
                         "rmse_paper_backfit": C.rmse(err["paper+backfit"][p_][:, i]),
                         "mean_error_default": float(np.mean(ed)), "mean_error_literal": float(np.mean(el)),
                         "errors_default": ed, "errors_literal": el}
            row["targets"].append(t)
        per_snr.append(row)
    wall = time.perf_counter() - t_start

    # report (a)
    print("(a) grid peaks (literal refine=False vs compiled exact paper path) and refined |literal - compiled|"
          " / CRB(all unknown)")
    hdr = f"{'scenario':<16} | {'CPIs':>4} | {'grid equal':>10} | {'max dtheta/CRB':>14} | {'max dv_r/CRB':>12}"
    print(hdr)
    print("-" * len(hdr))
    groups = {}
    for r in cpis:
        groups.setdefault(r["scenario"].replace(" (b)", ""), []).append(r)
    for name, rs in groups.items():
        with_grid = [r for r in rs if "grid_equal" in r]
        n_eq = sum(r["grid_equal"] for r in with_grid)
        mth = max(max(r["refined_distance_crb"]["theta0_deg"]) for r in rs)
        mv = max(max(r["refined_distance_crb"]["v_r"]) for r in rs)
        print(f"{name:<16} | {len(rs):4d} | {n_eq:4d}/{len(with_grid):<5d} | {mth:14.2e} | {mv:12.2e}")
        if with_grid:
            checks.add(f"{name}: equal grid peaks and beams on every CPI", n_eq == len(with_grid),
                       f"{n_eq}/{len(with_grid)}")
        checks.add(f"{name}: refined theta0 and v_r within {args.crb_fraction:g} CRB on every CPI",
                   all(r["refined_grid_equal"] for r in rs) and max(mth, mv) <= args.crb_fraction,
                   f"max {max(mth, mv):.2e} CRB over {len(rs)} CPIs")
    # report (b)
    print(f"\n(b) Exp. 2 off-grid, {args.trials} trials per SNR: RMSE of the literal oracle, the fast path"
          f" ({FAST_PATH}) and the default compiled estimator (same CPIs)")
    hdr = (f"{'SNR dB':>6} | {'target':>6} | {'th lit':>8} {'th fast':>8} {'ratio':>6} {'th dflt':>8} {'ratio':>6} |"
           f" {'v lit':>7} {'v fast':>7} {'ratio':>6} {'v dflt':>7} {'ratio':>6} | {'v bias dflt':>11}"
           f" {'v bias lit':>10} | {'s/CPI lit':>9}")
    print(hdr)
    print("-" * len(hdr))
    for r in per_snr:
        for i, t in enumerate(r["targets"]):
            th, v = t["theta0_deg"], t["v_r"]
            print(f"{r['snr_db']:6.1f} | {i + 1:6d} | {th['rmse_literal']:8.5f} {th['rmse_fast']:8.5f}"
                  f" {th['ratio_fast']:6.3f} {th['rmse_default']:8.5f} {th['ratio']:6.3f} |"
                  f" {v['rmse_literal']:7.4f} {v['rmse_fast']:7.4f} {v['ratio_fast']:6.3f}"
                  f" {v['rmse_default']:7.4f} {v['ratio']:6.3f} |"
                  f" {v['mean_error_default']:11.4f} {v['mean_error_literal']:10.4f} |"
                  f" {r['time_per_cpi_median_s']['literal']:9.2f}")
            for p_, q in (("theta0", th), ("v_r", v)):
                checks.add(f"{r['snr_db']:g} dB target {i + 1} {p_} RMSE fast path/literal within"
                           f" {args.rmse_tol:.0%}", abs(q["ratio_fast"] - 1.0) <= args.rmse_tol,
                           f"ratio {q['ratio_fast']:.4f}")
    print("units: theta0 deg, v_r m/s; bias = mean error over the trials; target 1 = 10 deg / 1500 m/s,"
          " target 2 = 8 deg / 4500 m/s")
    print("diagnostic (not an acceptance check): RMSE of the exact paper path + 1 backfitting cycle (it should"
          " match the default) and default/literal with its paired bootstrap 95 % interval")
    boot = np.random.default_rng(args.seed + 1)
    for r in per_snr:
        for i, t in enumerate(r["targets"]):
            th, v = t["theta0_deg"], t["v_r"]
            ci = {p_: _ratio_interval(t[p_]["errors_default"], t[p_]["errors_literal"], boot) for p_ in REPORTED}
            for p_ in REPORTED:
                t[p_]["ratio_default_ci95"] = ci[p_]
            print(f"  {r['snr_db']:6.1f} dB target {i + 1}: theta0 {th['rmse_paper_backfit']:.5f} deg, v_r"
                  f" {v['rmse_paper_backfit']:.4f} m/s; default/literal theta0 {th['ratio']:.3f}"
                  f" [{ci['theta0_deg'][0]:.3f}, {ci['theta0_deg'][1]:.3f}], v_r {v['ratio']:.3f}"
                  f" [{ci['v_r'][0]:.3f}, {ci['v_r'][1]:.3f}]")

    # (c) default vs fast path on many more CPIs
    large = []
    for snr in args.snr if args.large_trials > 0 else []:
        err = {k: {p_: np.full((args.large_trials, 2), np.nan) for p_ in C.PARAMS} for k in ("default", "fast")}
        for trial in range(args.large_trials):
            truth = scenarios.exp2(snr, rng=rng, offgrid=True)
            X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=C.new_seed(rng))
            C.estimate_trial(default, X, truth, 2, err["default"], trial)
            C.estimate_trial(fast, X, truth, 2, err["fast"], trial)
        row = {"snr_db": snr, "trials": args.large_trials, "targets": []}
        for i in range(2):
            t = {}
            for p_ in REPORTED:
                ed, ef = err["default"][p_][:, i], err["fast"][p_][:, i]
                t[p_] = {"rmse_default": C.rmse(ed), "rmse_fast": C.rmse(ef), "ratio": C.rmse(ed) / C.rmse(ef),
                         "ratio_ci95": _ratio_interval(ed, ef, boot)}
            row["targets"].append(t)
        large.append(row)
    if large:
        print(f"\n(c) Exp. 2 off-grid, {args.large_trials} further trials per SNR: RMSE default / fast path"
              " (paired bootstrap 95 % interval)")
        for r in large:
            for i, t in enumerate(r["targets"]):
                line = "  ".join(f"{p_} {q['rmse_default']:.5g} / {q['rmse_fast']:.5g} = {q['ratio']:.3f}"
                                 f" [{q['ratio_ci95'][0]:.3f}, {q['ratio_ci95'][1]:.3f}]" for p_, q in t.items())
                print(f"  {r['snr_db']:6.1f} dB target {i + 1}: {line}")
                for p_, q in t.items():
                    checks.add(f"(c) {r['snr_db']:g} dB target {i + 1} {p_} RMSE default/fast path <= 1 +"
                               f" {args.rmse_tol:g} ({args.large_trials} trials)", q["ratio"] <= 1 + args.rmse_tol,
                               f"ratio {q['ratio']:.4f}")
    print(f"loop wall time {wall:.1f} s\n")
    rc = checks.report()
    C.write_json(args.out, {"name": "literal_vs_compiled", "args": {k: str(v) if isinstance(v, Path) else v
                                                                   for k, v in vars(args).items()},
                            "environment": env, "paper_path": PAPER, "fast_path": FAST_PATH,
                            "per_snr": per_snr, "large_sample": large, "cpis": cpis,
                            "checks": checks.items, "passed": checks.passed, "trials": raw})
    return rc


if __name__ == "__main__":
    sys.exit(main())

"""Time one Table-1 CPI: compiled D-SR-SIC (1 and 2 threads) vs the NumPy reference, plain MUSIC, X.sum().

Scenario: paper Table 1 (4 targets, M = 16, K = 25000, T = 1 ms), default grid and refinement, multi-beam
10 deg. Every timed call gets a freshly simulated CPI (simulation outside the timed region; all methods
see the same sequence of CPIs, interleaved repeat by repeat so that load changes hit them alike); one
untimed warm-up call per configuration. Reported: median over the repeats.

* compiled  : ``dsrsic_cpp.Estimator(..., beam_spacing_deg=10)``, n_threads = 1 and 2, default options.
* reference : ``dsrsic_cpp.reference.Estimator`` with the same options (automatic decimation; with
  ``--full-rate`` also decimation = 1, timed against the compiled estimator at decimation = 1). Options the
  reference does not accept (e.g. ``backfit_cycles``) are set to the reference's behaviour in an extra
  compiled configuration, "compiled matched", which is then the one compared and timed against it.
* MUSIC     : sample covariance ``X X^H / K``, ``np.linalg.eigh``, 181-point spectrum over [-90, 90] deg with
  a P = 4 signal subspace (for context: the classical subspace method's cost on the same CPI).
* X.sum()   : one streaming pass over the CPI (memory-bandwidth floor).

BLAS threads (NumPy reference and MUSIC) are set by ``--blas-threads`` (default 1) before NumPy is
imported, so the 1-thread ratios compare single-threaded code on both sides.

Acceptance: reference / compiled >= 20 at 1 thread (same settings, automatic decimation), and compiled and
reference agree on every benchmarked CPI (grid indices equal, theta0 within 0.01 deg, v_r within 0.5 m/s).
"""

from __future__ import annotations

import argparse
import inspect
import os
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "experiments"))


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--repeats", type=int, default=10, help="timed calls of compiled/MUSIC/sum (default 10)")
    p.add_argument("--ref-repeats", type=int, default=2, help="timed calls of the reference (default 2)")
    p.add_argument("--full-rate", action="store_true",
                   help="also time reference and compiled at decimation = 1 (reference: several s per call)")
    p.add_argument("--full-ref-repeats", type=int, default=1, help="reference calls at full rate (default 1)")
    p.add_argument("--full-repeats", type=int, default=3, help="compiled calls at full rate (default 3)")
    p.add_argument("--seed", type=int, default=2026, help="seed of np.random.default_rng (default 2026)")
    p.add_argument("--beam-spacing", type=float, default=10.0, help="multi-beam spacing [deg] (default 10)")
    p.add_argument("--blas-threads", type=int, default=1, help="OpenBLAS/MKL threads (default 1)")
    p.add_argument("--reference-file", default=None,
                   help="load dsrsic_cpp.reference from this file instead of the installed package")
    p.add_argument("--min-ratio", type=float, default=20.0, help="acceptance: reference/compiled at 1 thread")
    p.add_argument("--out", type=Path, default=HERE / "results" / "bench_table1.json", help="JSON output")
    return p.parse_args(argv)


def music_spectrum(X, ula, n_signals: int = 4, n_points: int = 181):
    """Plain MUSIC: sample covariance, eigh, noise-subspace pseudo-spectrum on a [-90, 90] deg grid."""
    import numpy as np

    M, K = X.shape
    R = (X @ X.conj().T) / K
    _, V = np.linalg.eigh(R)  # ascending eigenvalues
    En = V[:, : M - n_signals]
    theta = np.radians(np.linspace(-90.0, 90.0, n_points))
    m = np.arange(M)[:, None]
    A = np.exp(-1j * 2 * np.pi / ula.wavelength * ula.spacing * m * np.sin(theta)[None, :])
    return 1.0 / np.sum(np.abs(En.conj().T @ A) ** 2, axis=0)


def agreement(res_c, res_r, th_tol=0.01, v_tol=0.5):
    """Target-by-target (extraction order) comparison; returns (ok, rows)."""
    rows, ok = [], len(res_c.targets) == len(res_r.targets)
    for c, r in zip(res_c.targets, res_r.targets):
        row = {"grid_index_c": c.grid_index, "grid_index_r": r.grid_index,
               "dtheta_deg": c.theta0_deg - r.theta0_deg, "dv_r": c.v_r - r.v_r}
        row["ok"] = (tuple(c.grid_index) == tuple(r.grid_index) and abs(row["dtheta_deg"]) <= th_tol
                     and abs(row["dv_r"]) <= v_tol)
        ok = ok and row["ok"]
        rows.append(row)
    return ok, rows


def main(args) -> int:
    import numpy as np  # imported here: BLAS thread variables are set first

    import _common as C
    import dsrsic_cpp as ds
    from dsrsic_cpp import scenarios

    ref, ref_info = C.load_reference(args.reference_file)
    ula, sampling = scenarios.reference_array()
    P = len(scenarios.TABLE1)
    base = {"beam_spacing_deg": args.beam_spacing}
    defaults = ds.Options()

    # Same settings on both sides; options the reference lacks fall back to the reference's behaviour.
    ref_params = inspect.signature(ref.Estimator.__init__).parameters
    if any(q.kind is inspect.Parameter.VAR_KEYWORD for q in ref_params.values()):
        ref_params = {**ref_params, "beam_spacing_deg": None, "decimation": None}  # **kwargs takes them
    matched, ref_extra, notes = dict(base), {}, []
    if "backfit_cycles" in ref_params:
        ref_extra["backfit_cycles"] = defaults.backfit_cycles  # pass the compiled default explicitly
    elif defaults.backfit_cycles != 0:
        matched["backfit_cycles"] = 0
        notes.append(f"reference has no backfit_cycles option (no backfitting): it is compared with the"
                     f" compiled estimator at backfit_cycles=0 ('compiled matched'); the compiled default is"
                     f" {defaults.backfit_cycles}")
    ref_kw = {k: v for k, v in matched.items() if k in ref_params} | ref_extra

    configs = {  # name -> (estimator, repeats)
        "compiled 1 thread": (ds.Estimator(ula, sampling, **base, n_threads=1), args.repeats),
        "compiled 2 threads": (ds.Estimator(ula, sampling, **base, n_threads=2), args.repeats),
    }
    key_c1 = "compiled 1 thread"
    if matched != base:
        configs["compiled matched 1 thread"] = (ds.Estimator(ula, sampling, **matched, n_threads=1),
                                                args.repeats)
        key_c1 = "compiled matched 1 thread"
    configs["reference"] = (ref.Estimator(ula, sampling, **ref_kw), args.ref_repeats)
    if args.full_rate:
        configs["compiled full rate 1 thread"] = (
            ds.Estimator(ula, sampling, **matched, decimation=1, n_threads=1), args.full_repeats)
        configs["reference full rate"] = (ref.Estimator(ula, sampling, **ref_kw, decimation=1),
                                          args.full_ref_repeats)
    configs["MUSIC (numpy)"] = (lambda X, n_targets: music_spectrum(X, ula, n_targets), args.repeats)
    configs["X.sum() (numpy)"] = (lambda X, n_targets: X.sum(), args.repeats)

    env = C.environment("1 and 2 (compiled), reference single-threaded",
                        blas_threads=args.blas_threads, reference=ref_info["file"],
                        reference_matches_source_tree=ref_info["matches_source_tree"])
    print(f"bench_table1: one Table-1 CPI (M = 16, K = 25000, {P} targets), multi-beam"
          f" {args.beam_spacing:g} deg, default grid/refinement, decimation D ="
          f" {configs[key_c1][0].decimation}")
    C.print_environment(env)
    if not ref_info["matches_source_tree"]:
        print("NOTE: the imported reference differs from python/dsrsic_cpp/reference.py (reinstall the package"
              " or pass --reference-file)")
    for n in notes:
        print("NOTE: " + n)

    rng = np.random.default_rng(args.seed)
    n_cpi = max(r for _, r in configs.values())
    cpis = []
    for _ in range(n_cpi + 1):  # CPI 0 is the warm-up
        truth = scenarios.table1(rng=rng)
        cpis.append((truth, C.new_seed(rng)))

    times = {k: [] for k in configs}
    results = {k: [] for k in configs}
    for i, (truth, seed) in enumerate(cpis):
        for name, (est, reps) in configs.items():
            if i > reps:
                continue
            X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=seed)  # fresh, outside the timer
            f = est.estimate if hasattr(est, "estimate") else est
            t0 = time.perf_counter()
            r = f(X, n_targets=P)
            dt = time.perf_counter() - t0
            if i > 0:  # i = 0: warm-up
                times[name].append(dt)
                results[name].append(r)
            del X
    med = {k: float(np.median(v)) for k, v in times.items()}

    print(f"{'configuration':<30} {'calls':>5} {'median ms':>11} {'min ms':>10} {'max ms':>10}")
    print("-" * 70)
    for k, v in times.items():
        print(f"{k:<30} {len(v):5d} {med[k] * 1e3:11.2f} {min(v) * 1e3:10.2f} {max(v) * 1e3:10.2f}")
    print()

    c1, c2, cd = med[key_c1], med["compiled 2 threads"], med["compiled 1 thread"]
    ratios = {
        f"reference / {key_c1}": med["reference"] / c1,
        "reference / compiled 2 threads": med["reference"] / c2,
        "compiled 1 thread / compiled 2 threads (speed-up)": cd / c2,
        "compiled 1 thread / MUSIC": cd / med["MUSIC (numpy)"],
        "compiled 1 thread / X.sum()": cd / med["X.sum() (numpy)"],
        "MUSIC / X.sum()": med["MUSIC (numpy)"] / med["X.sum() (numpy)"],
    }
    if key_c1 != "compiled 1 thread":
        ratios["compiled 1 thread (default) / compiled matched 1 thread"] = cd / c1
    if args.full_rate:
        ratios["reference full rate / compiled full rate 1 thread"] = (
            med["reference full rate"] / med["compiled full rate 1 thread"])
        ratios[f"reference full rate / {key_c1}"] = med["reference full rate"] / c1
    print("ratios (medians, this run):")
    for k, v in ratios.items():
        print(f"  {k:<58} {v:10.2f}")
    print()

    # Agreement on the CPIs the reference was timed on (same CPI index -> same data).
    checks = C.Checks()
    agree = {}
    pairs = [("reference", key_c1)]
    if args.full_rate:
        pairs.append(("reference full rate", "compiled full rate 1 thread"))
    for rk, ck in pairs:
        rows_all, ok_all = [], True
        for j, rr in enumerate(results[rk]):
            ok, rows = agreement(results[ck][j], rr)
            ok_all &= ok
            rows_all.append(rows)
        agree[rk] = rows_all
        worst_th = max(abs(x["dtheta_deg"]) for rows in rows_all for x in rows)
        worst_v = max(abs(x["dv_r"]) for rows in rows_all for x in rows)
        print(f"agreement {ck} vs {rk} on {len(rows_all)} CPI(s): grid indices equal and within 0.01 deg /"
              f" 0.5 m/s: {'yes' if ok_all else 'NO'} (max |dtheta| = {worst_th:.2e} deg, max |dv_r| ="
              f" {worst_v:.2e} m/s)")
        checks.add(f"{ck} agrees with {rk} (grid indices, theta0 0.01 deg, v_r 0.5 m/s)", ok_all,
                   f"max |dtheta| {worst_th:.2e} deg, max |dv_r| {worst_v:.2e} m/s")
    same = all(a.targets == b.targets for a, b in zip(results["compiled 1 thread"],
                                                       results["compiled 2 threads"]))
    print(f"compiled 1 thread vs 2 threads bit-identical on all {len(results['compiled 2 threads'])} CPIs:"
          f" {'yes' if same else 'NO'}")
    print()
    r1 = ratios[f"reference / {key_c1}"]
    checks.add(f"reference / compiled at 1 thread >= {args.min_ratio:g}", r1 >= args.min_ratio,
               f"{r1:.2f} = {med['reference'] * 1e3:.1f} ms / {c1 * 1e3:.1f} ms")
    rc = checks.report()

    C.write_json(args.out, {
        "name": "bench_table1",
        "args": {k: str(v) if isinstance(v, Path) else v for k, v in vars(args).items()},
        "environment": env, "reference": ref_info, "notes": notes,
        "decimation": configs[key_c1][0].decimation, "matched_options": matched, "reference_options": ref_kw,
        "times_s": times, "median_s": med, "ratios": ratios,
        "agreement": agree, "threads_bit_identical": same,
        "checks": checks.items, "passed": checks.passed,
    })
    return rc


if __name__ == "__main__":
    _args = parse()
    for _k in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[_k] = str(_args.blas_threads)  # before NumPy is imported
    sys.exit(main(_args))

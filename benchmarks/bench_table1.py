"""Time one Table-1 CPI: compiled D-SR-SIC (1 and 2 threads) vs the NumPy reference, plain MUSIC, X.sum().

Scenario: paper Table 1 (4 targets, M = 16, K = 25000, T = 1 ms), default grid and refinement, multi-beam
10 deg. Every timed call gets a freshly simulated CPI (simulation outside the timed region; all methods
see the same sequence of CPIs, interleaved repeat by repeat so that load changes hit them alike); one
untimed warm-up call per configuration. Reported: median over the repeats.

Every timed call reads its CPI from memory, not from cache (the real-time issue's rule): each CPI is
simulated twice the last-level cache (2 x 32 MiB here, ~11 CPIs) ahead of its call (``_common.lagged``),
so that the CPI has left every cache while the estimators' own tables stay as warm as in a long-running
process. ``--warm-cache`` simulates it just before its call instead, as this script did until 2026-12-22:
then the CPI is still in the last-level cache and ``X.sum()`` takes ~0.24 ms instead of ~0.45 ms, which
flattered the ``X.sum()`` ratio's denominator and shrank the front end's share of every time.

* compiled  : ``dsrsic_cpp.Estimator(..., beam_spacing_deg=10)``, n_threads = 1 and 2, default options (the
  fast path: automatic decimation, grid thinning, FFT Step 1).
* reference : ``dsrsic_cpp.reference.Estimator`` with the same settings: every option of the compiled
  facade is passed explicitly. An option the reference does not accept is set, in an extra compiled
  configuration "compiled matched 1 thread", to the value that reproduces the reference's behaviour
  (``REFERENCE_BEHAVIOUR``); that configuration is then the one compared with and timed against it. With
  the current reference (it has every option) there is no such configuration.
* ``--full-rate``: also the literal path on both sides, ``decimation=1, max_thinning_loss_db=0,
  search_decimation=1`` (compiled additionally ``use_fft=False``: "compiled exact path"), a few seconds per
  reference call.
* compiled complex64 1 thread / 2 threads: the compiled 1- and 2-thread estimators on the same CPI
  converted to complex64 (``X.astype(np.complex64)``, outside the timed region): the front end reads half
  the bytes. Printed: the time ratio to complex128 and the largest estimate difference between the two
  precisions on the same CPI; acceptance: their RMS errors against the truth (theta0, v_r) within 3 %.
* MUSIC     : sample covariance ``X X^H / K``, ``np.linalg.eigh``, 181-point spectrum over [-90, 90] deg with
  a P = 4 signal subspace (for context: the classical subspace method's cost on the same CPI).
* X.sum()   : one streaming pass over the CPI (memory-bandwidth floor).

BLAS threads (NumPy reference and MUSIC) are set by ``--blas-threads`` (default 1) before NumPy is
imported, so the 1-thread ratios compare single-threaded code on both sides.

Allocator: glibc serves a 6.4 MB array (one CPI, or MUSIC's ``X.conj()`` temporary) by a fresh ``mmap``
or from the heap depending on its dynamic mmap threshold, i.e. on which large blocks the process happened
to free before. With fresh mappings every call pays the page faults of its temporaries (measured: MUSIC
4.0 ms instead of 2.9 ms, X.sum() 0.50 instead of 0.28 ms, compiled 3.65 instead of 3.4 ms), and the
default and ``--full-rate`` runs disagreed by that much. The script therefore pins the thresholds with
``mallopt`` (mmap threshold 32 MiB, trim threshold 128 MiB) before anything is allocated: the steady state
of a long-running process, the same for every configuration and both modes. ``--malloc-default`` keeps
glibc's dynamic behaviour.

Acceptance (issue "Fast path"):

* reference / compiled >= 20 at 1 thread, same settings (automatic decimation), and compiled and reference
  agree on every CPI the reference was timed on (grid indices equal, theta0 within 0.01 deg, v_r within
  0.5 m/s; with ``--full-rate`` also compiled exact path vs reference literal);
* compiled 1 thread <= 1.0 x NumPy MUSIC (INFO line for the stretch goal 0.5 x; INFO lines also for the
  other per-CPI goals of the real-time issue: <= 4 passes of X.sum(), complex64 <= 0.6 x complex128,
  2 threads >= 1.5 x 1 thread);
* with ``--full-rate``: reference literal (decimation = 1, max_thinning_loss_db = 0) / compiled default at
  1 thread >= 1000;
* every timed compiled call finds all four Table-1 targets within 0.2 deg and 10 m/s;
* compiled 1 and 2 threads bit-identical, for complex128 and for complex64 input;
* complex64 input: RMS errors against the truth (theta0, v_r) within 3 % of complex128's on the same CPIs.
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

#: The exact (paper-literal) path: full rate, every grid point, direct Step-1 correlation.
EXACT = {"decimation": 1, "max_thinning_loss_db": 0.0, "use_fft": False, "search_decimation": 1}

#: Options a (possibly older) reference may not accept -> compiled value reproducing the reference's
#: behaviour without that option (an older reference had no backfitting).
REFERENCE_BEHAVIOUR = {"backfit_cycles": 0}


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--repeats", type=int, default=30, help="timed calls of compiled/MUSIC/sum (default 30)")
    p.add_argument("--ref-repeats", type=int, default=5, help="timed calls of the reference (default 5)")
    p.add_argument("--full-rate", action="store_true",
                   help="also time the literal path (decimation = 1, no thinning) of reference and compiled"
                        " (reference: several s per call)")
    p.add_argument("--full-ref-repeats", type=int, default=1, help="reference literal calls (default 1)")
    p.add_argument("--full-repeats", type=int, default=3, help="compiled exact-path calls (default 3)")
    p.add_argument("--seed", type=int, default=2026, help="seed of np.random.default_rng (default 2026)")
    p.add_argument("--beam-spacing", type=float, default=10.0, help="multi-beam spacing [deg] (default 10)")
    p.add_argument("--blas-threads", type=int, default=1, help="OpenBLAS/MKL threads (default 1)")
    p.add_argument("--warm-cache", action="store_true",
                   help="time each call on a CPI simulated just before it, still in the caches (the default"
                        " simulates each CPI twice the last-level cache ahead of its call, so that every"
                        " method reads it from memory)")
    p.add_argument("--malloc-default", action="store_true",
                   help="keep glibc's dynamic mmap/trim thresholds (default: pinned, see the docstring)")
    p.add_argument("--reference-file", default=None,
                   help="load dsrsic_cpp.reference from this file instead of the installed package")
    p.add_argument("--min-ratio", type=float, default=20.0, help="acceptance: reference/compiled at 1 thread")
    p.add_argument("--max-music-ratio", type=float, default=1.0,
                   help="acceptance: compiled 1 thread / MUSIC (default 1.0)")
    p.add_argument("--stretch-music-ratio", type=float, default=0.5,
                   help="stretch goal (INFO): compiled 1 thread / MUSIC (default 0.5)")
    p.add_argument("--min-full-ratio", type=float, default=1000.0,
                   help="acceptance (--full-rate): reference literal / compiled default 1 thread")
    p.add_argument("--theta-tol", type=float, default=0.2, help="detection tolerance on theta0 [deg]")
    p.add_argument("--v-tol", type=float, default=10.0, help="detection tolerance on v_r [m/s]")
    p.add_argument("--out", type=Path, default=None,
                   help="JSON output (default results/bench_table1.json, with --full-rate"
                        " results/bench_table1_full_rate.json)")
    args = p.parse_args(argv)
    if args.out is None:
        args.out = HERE / "results" / ("bench_table1_full_rate.json" if args.full_rate else "bench_table1.json")
    return args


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


def same_settings(ds, ref, opts: dict):
    """Reference keyword arguments for the compiled options ``opts`` (compiled defaults for the rest).

    Returns ``(ref_kw, compiled_kw, notes)``: ``compiled_kw`` equals ``opts`` unless the reference lacks an
    option, in which case it is set to the value in ``REFERENCE_BEHAVIOUR``.
    """
    comp = {k: q.default for k, q in inspect.signature(ds.Estimator.__init__).parameters.items()
            if q.kind is inspect.Parameter.KEYWORD_ONLY and k != "n_threads"}
    # the facade takes its options as ``**options``: their names and defaults are the shared option table
    from dsrsic_cpp import _validate
    comp |= {k: v for k, v in _validate.OPTION_DEFAULTS.items() if k != "n_threads"}
    ref_params = inspect.signature(ref.Estimator.__init__).parameters
    any_kw = any(q.kind is inspect.Parameter.VAR_KEYWORD for q in ref_params.values())
    ref_kw, compiled_kw, notes = {}, dict(opts), []
    for k, default in comp.items():
        value = opts.get(k, default)
        if k in ref_params or any_kw:
            ref_kw[k] = value
        elif k in REFERENCE_BEHAVIOUR:
            if value != REFERENCE_BEHAVIOUR[k]:
                compiled_kw[k] = REFERENCE_BEHAVIOUR[k]
                notes.append(f"the reference has no {k} option: it is compared with the compiled estimator at"
                             f" {k}={REFERENCE_BEHAVIOUR[k]!r} ('compiled matched'); compiled value {value!r}")
        else:
            notes.append(f"the reference has no {k} option and its behaviour is unknown: settings may differ")
    return ref_kw, compiled_kw, notes


def main(args) -> int:
    import numpy as np  # imported here: BLAS thread variables are set first

    import _common as C
    import dsrsic_cpp as ds
    from dsrsic_cpp import scenarios

    args.malloc_state = "glibc default (dynamic)" if args.malloc_default else C.pin_malloc()
    llc = C.last_level_cache_bytes()
    ahead = 0 if args.warm_cache else 2 * llc
    args.cache_state = ("warm: each CPI is simulated just before its call and still in the caches"
                        if args.warm_cache else
                        f"from memory: each CPI is simulated {ahead >> 20} MiB of other CPIs ahead of its call"
                        f" (twice the {llc >> 20} MiB last-level cache)")
    ref, ref_info = C.load_reference(args.reference_file)
    ula, sampling = scenarios.reference_array()
    P = len(scenarios.TABLE1)
    base = {"beam_spacing_deg": args.beam_spacing}
    ref_kw, matched, notes = same_settings(ds, ref, base)

    configs = {  # name -> (estimator, repeats)
        "compiled 1 thread": (ds.Estimator(ula, sampling, **base, n_threads=1), args.repeats),
        "compiled 2 threads": (ds.Estimator(ula, sampling, **base, n_threads=2), args.repeats),
        # the same without the per-target CRB (Options::uncertainty), to measure its cost alongside
        "compiled 1 thread, no CRB": (ds.Estimator(ula, sampling, **base, n_threads=1, uncertainty=False),
                                      args.repeats),
    }
    # complex64 input (converted outside the timer): the same estimators as "compiled 1/2 thread(s)"
    configs["compiled complex64 1 thread"] = (configs["compiled 1 thread"][0], args.repeats)
    configs["compiled complex64 2 threads"] = (configs["compiled 2 threads"][0], args.repeats)
    key_c1 = "compiled 1 thread"
    if matched != base:
        key_c1 = "compiled matched 1 thread"
        configs[key_c1] = (ds.Estimator(ula, sampling, **matched, n_threads=1), args.repeats)
    configs["reference"] = (ref.Estimator(ula, sampling, **ref_kw), args.ref_repeats)
    pairs = [("reference", key_c1)]
    ref_full_kw = {}
    if args.full_rate:
        ref_full_kw, matched_full, notes_full = same_settings(ds, ref, base | EXACT)
        notes += [n for n in notes_full if n not in notes]
        configs["compiled exact path 1 thread"] = (ds.Estimator(ula, sampling, **matched_full, n_threads=1),
                                                   args.full_repeats)
        configs["reference literal"] = (ref.Estimator(ula, sampling, **ref_full_kw), args.full_ref_repeats)
        pairs.append(("reference literal", "compiled exact path 1 thread"))
    configs["MUSIC (numpy)"] = (lambda X, n_targets: music_spectrum(X, ula, n_targets), args.repeats)
    configs["X.sum() (numpy)"] = (lambda X, n_targets: X.sum(), args.repeats)
    compiled_keys = [k for k in configs if k.startswith("compiled")]
    estimator_keys = [k for k in configs if k.startswith(("compiled", "reference"))]

    try:
        blas = np.show_config(mode="dicts")["Build Dependencies"]["blas"]
        blas_name = f"{blas.get('name')} {blas.get('version', '')}".strip()
    except Exception:  # noqa: BLE001 -- informational only
        blas_name = "unknown"
    env = C.environment("1 and 2 (compiled), reference and MUSIC single-threaded unless --blas-threads",
                        blas_threads=args.blas_threads, blas=blas_name, malloc=args.malloc_state,
                        cache=args.cache_state,
                        reference=ref_info["file"],
                        reference_matches_source_tree=ref_info["matches_source_tree"],
                        reference_matches_git_head=ref_info["matches_git_head"])
    print(f"bench_table1: one Table-1 CPI (M = 16, K = 25000, {P} targets), multi-beam"
          f" {args.beam_spacing:g} deg, default grid/refinement, decimation D ="
          f" {configs[key_c1][0].decimation}")
    C.print_environment(env)
    print(f"reference options: {ref_kw}")
    if args.full_rate:
        print(f"reference literal options: {ref_full_kw}")
    if not ref_info["matches_source_tree"]:
        why = ("it matches git HEAD: uncommitted edits" if ref_info["matches_git_head"]
               else "and from git HEAD: reinstall the package")
        print("NOTE: the imported reference differs from python/dsrsic_cpp/reference/engineered.py in the working tree"
              f" ({why} or pass --reference-file)")
    for n in notes:
        print("NOTE: " + n)
    print(f"NOTE: MUSIC, X.sum() and the reference run with BLAS threads = {args.blas_threads}"
          f" (OPENBLAS_NUM_THREADS/MKL_NUM_THREADS set before NumPy is imported; {blas_name})")
    print()

    rng = np.random.default_rng(args.seed)
    n_cpi = max(r for _, r in configs.values())
    cpis = []
    for _ in range(n_cpi + 1):  # CPI 0 is the warm-up
        truth = scenarios.table1(rng=rng)
        cpis.append((truth, C.new_seed(rng)))

    times = {k: [] for k in configs}
    results = {k: [] for k in configs}
    detect = {k: [] for k in estimator_keys}  # per timed call: all P targets within tolerance
    worst = {k: [0.0, 0.0] for k in estimator_keys}  # max |dtheta|, max |dv_r| over timed calls
    rmse = {k: [] for k in estimator_keys}  # (dtheta, dv_r) of every matched target of every timed call
    meter = C.CpuMeter()
    t_loop = time.perf_counter()
    loop_section = meter.section("whole loop")
    loop_section.__enter__()
    calls = [(i, name) for i in range(len(cpis)) for name, (_, reps) in configs.items() if i <= reps]

    def make(call):  # the CPI of one call, simulated outside the timer (ahead of the call unless --warm-cache)
        truth, seed = cpis[call[0]]
        X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=seed)
        return X.astype(np.complex64) if "complex64" in call[1] else X

    for (i, name), X in C.lagged(calls, make, ahead):
        truth = cpis[i][0]
        est = configs[name][0]
        f = est.estimate if hasattr(est, "estimate") else est
        with meter.section(name if i > 0 else "warm-up"):
            t0 = time.perf_counter()
            r = f(X, n_targets=P)
            dt = time.perf_counter() - t0
        if i > 0:  # i = 0: warm-up
            times[name].append(dt)
            results[name].append(r)
            if name in detect:
                e = C.matched_errors(truth, r.targets)
                th = [abs(x["theta0_deg"]) for x in e]
                vv = [abs(x["v_r"]) for x in e]
                detect[name].append(bool(all(a <= args.theta_tol and b <= args.v_tol
                                             for a, b in zip(th, vv))))
                worst[name] = [max(worst[name][0], *th), max(worst[name][1], *vv)]
                rmse[name] += list(zip(th, vv))
        del X
    loop_section.__exit__(None, None, None)
    wall = time.perf_counter() - t_loop
    med = {k: float(np.median(v)) for k, v in times.items()}
    cpu = meter.summary()

    print(f"{'configuration':<30} {'calls':>5} {'median ms':>11} {'min ms':>10} {'max ms':>10} {'own cores':>9}"
          f" {'others':>6}")
    print("-" * 87)
    for k, v in times.items():
        c = cpu[k]
        cores = (f" {c['own_cores']:9.2f} {c['other_cores']:6.2f}" if c["wall_s"] >= 1.0
                 else f" {'-':>9} {'-':>6}")
        print(f"{k:<30} {len(v):5d} {med[k] * 1e3:11.2f} {min(v) * 1e3:10.2f} {max(v) * 1e3:10.2f}{cores}")
    print("own cores = this process's CPU time / wall time during the timed calls; others = busy time of all"
          " other processes / wall time (/proc/stat); shown when the timed calls add up to >= 1 s (10 ms"
          " accounting ticks)")
    print(f"(loop wall time {wall:.1f} s, simulation included; other processes kept"
          f" {cpu['whole loop']['other_cores']:.2f} cores busy on average during the loop; load average at the"
          f" end {C._loadavg()})")
    print()

    c1, c2, cd = med[key_c1], med["compiled 2 threads"], med["compiled 1 thread"]
    ratios = {
        f"reference / {key_c1}": med["reference"] / c1,
        "reference / compiled 2 threads": med["reference"] / c2,
        "compiled 1 thread / compiled 2 threads (speed-up)": cd / c2,
        "compiled 1 thread / MUSIC": cd / med["MUSIC (numpy)"],
        "compiled 1 thread / X.sum()": cd / med["X.sum() (numpy)"],
        "compiled complex64 / complex128, 1 thread": med["compiled complex64 1 thread"] / cd,
        "compiled complex64 / complex128, 2 threads": med["compiled complex64 2 threads"] / c2,
        "compiled complex64 1 thread / 2 threads (speed-up)": (med["compiled complex64 1 thread"]
                                                               / med["compiled complex64 2 threads"]),
        "MUSIC / X.sum()": med["MUSIC (numpy)"] / med["X.sum() (numpy)"],
    }
    if key_c1 != "compiled 1 thread":
        ratios[f"compiled 1 thread (default) / {key_c1}"] = cd / c1
    if args.full_rate:
        ratios["reference literal / compiled exact path 1 thread"] = (
            med["reference literal"] / med["compiled exact path 1 thread"])
        ratios["reference literal / compiled 1 thread"] = med["reference literal"] / cd
        ratios["compiled exact path / compiled 1 thread"] = med["compiled exact path 1 thread"] / cd
    # same CPI, consecutive calls: the paired difference cancels most of the load changes of a shared machine
    paired = np.subtract(times["compiled 1 thread"], times["compiled 1 thread, no CRB"])
    crb_cost = float(np.median(paired))
    crb_cost_min = min(times["compiled 1 thread"]) - min(times["compiled 1 thread, no CRB"])
    print(f"per-target CRB (uncertainty=True, the default): {crb_cost * 1e3:.3f} ms per CPI (median of the"
          f" paired per-CPI differences; difference of the minima {crb_cost_min * 1e3:.3f} ms), 1 thread,"
          f" against {med['compiled 1 thread, no CRB'] * 1e3:.2f} ms without it")
    print("ratios (medians, this run):")
    for k, v in ratios.items():
        print(f"  {k:<58} {v:10.2f}")
    print()

    checks = C.Checks()
    # Agreement on the CPIs the reference was timed on (same CPI index -> same data).
    agree = {}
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
    same64 = all(a.targets == b.targets for a, b in zip(results["compiled complex64 1 thread"],
                                                         results["compiled complex64 2 threads"]))
    # same CPI index -> same data: complex64 against complex128, target by target (extraction order), and
    # the accuracy of both against the truth (RMS over every target of every timed call)
    d64 = [(abs(a.theta0_deg - b.theta0_deg), abs(a.v_r - b.v_r))
           for r64, r128 in zip(results["compiled complex64 1 thread"], results["compiled 1 thread"])
           for a, b in zip(r64.targets, r128.targets)]
    d64_theta, d64_v = max(x[0] for x in d64), max(x[1] for x in d64)
    n_close = sum(all(abs(a.theta0_deg - b.theta0_deg) <= 1e-6 for a, b in zip(r64.targets, r128.targets))
                  for r64, r128 in zip(results["compiled complex64 1 thread"], results["compiled 1 thread"]))
    rms = {k: np.sqrt(np.mean(np.square(rmse[k]), axis=0)) for k in ("compiled 1 thread", "compiled complex64 1 thread")}
    acc64 = rms["compiled complex64 1 thread"] / rms["compiled 1 thread"]
    print(f"compiled complex64 vs complex128 on the same {len(results['compiled complex64 1 thread'])} CPIs:"
          f" {n_close} CPIs within 1e-6 deg on every target; max |dtheta0| = {d64_theta:.2e} deg, max |dv_r| ="
          f" {d64_v:.2e} m/s (the refinement's stopping decisions); RMS error vs truth complex64 / complex128:"
          f" theta0 {acc64[0]:.4f}, v_r {acc64[1]:.4f}; complex64 1 vs 2 threads bit-identical:"
          f" {'yes' if same64 else 'NO'}")
    print(f"detection vs truth (all {P} targets within {args.theta_tol:g} deg and {args.v_tol:g} m/s), per"
          " timed call:")
    for k in estimator_keys:
        print(f"  {k:<30} {sum(detect[k]):3d}/{len(detect[k]):<3d} calls complete; worst |dtheta| ="
              f" {worst[k][0]:.4f} deg, worst |dv_r| = {worst[k][1]:.3f} m/s")
    print()

    r1 = ratios[f"reference / {key_c1}"]
    checks.add(f"reference / {key_c1} >= {args.min_ratio:g} (same settings)", r1 >= args.min_ratio,
               f"{r1:.2f} = {med['reference'] * 1e3:.1f} ms / {c1 * 1e3:.2f} ms")
    rm = ratios["compiled 1 thread / MUSIC"]
    checks.add(f"compiled 1 thread <= {args.max_music_ratio:g} x NumPy MUSIC (BLAS threads ="
               f" {args.blas_threads})", rm <= args.max_music_ratio,
               f"{rm:.2f} x = {cd * 1e3:.2f} ms / {med['MUSIC (numpy)'] * 1e3:.2f} ms")
    if args.full_rate:
        rf = ratios["reference literal / compiled 1 thread"]
        checks.add(f"reference literal (decimation=1, max_thinning_loss_db=0) / compiled 1 thread (default)"
                   f" >= {args.min_full_ratio:g}", rf >= args.min_full_ratio,
                   f"{rf:.0f} = {med['reference literal']:.2f} s / {cd * 1e3:.2f} ms")
    n_calls = sum(len(detect[k]) for k in compiled_keys)
    n_ok = sum(sum(detect[k]) for k in compiled_keys)
    checks.add(f"every timed compiled call finds all {P} targets within {args.theta_tol:g} deg and"
               f" {args.v_tol:g} m/s", n_ok == n_calls,
               f"{n_ok}/{n_calls} calls; worst |dtheta| {max(worst[k][0] for k in compiled_keys):.4f} deg,"
               f" worst |dv_r| {max(worst[k][1] for k in compiled_keys):.3f} m/s")
    checks.add("compiled 1 thread and 2 threads bit-identical", same)
    checks.add("compiled complex64 1 thread and 2 threads bit-identical", same64)
    checks.add("compiled complex64 accuracy within 3 % of complex128 (RMS error vs truth, theta0 and v_r)",
               bool(np.all(np.abs(acc64 - 1.0) <= 0.03)), f"ratios theta0 {acc64[0]:.4f}, v_r {acc64[1]:.4f}")
    rc = checks.report()
    stretch = rm <= args.stretch_music_ratio
    print(f"INFO: stretch goal compiled 1 thread <= {args.stretch_music_ratio:g} x NumPy MUSIC:"
          f" {'met' if stretch else 'not met'} ({rm:.2f} x)")
    # the other goals of the real-time issue (INFO, not checks: the machine is shared and they are targets)
    goals = [
        ("compiled 1 thread <= 4 passes of X.sum()", "compiled 1 thread / X.sum()", "<=", 4.0),
        ("complex64 input <= 0.6 x complex128, 1 thread",
         "compiled complex64 / complex128, 1 thread", "<=", 0.6),
        ("one CPI on 2 threads >= 1.5 x 1 thread",
         "compiled 1 thread / compiled 2 threads (speed-up)", ">=", 1.5),
    ]
    issue_goals = {}
    for text, key, op, bound in goals:
        value = ratios[key]
        met = value <= bound if op == "<=" else value >= bound
        issue_goals[text] = {"ratio": key, "value": value, "bound": bound, "met": bool(met)}
        print(f"INFO: goal {text}: {'met' if met else 'not met'} ({value:.2f})")
    if c2 > cd:
        print(f"INFO: compiled 2 threads ({c2 * 1e3:.1f} ms) slower than 1 thread ({cd * 1e3:.1f} ms): another"
              " process probably held a core (libgomp's default spin-wait makes every barrier wait for the"
              " descheduled thread; OMP_WAIT_POLICY=passive avoids it, see benchmarks/README.md)")

    C.write_json(args.out, {
        "name": "bench_table1",
        "args": {k: str(v) if isinstance(v, Path) else v for k, v in vars(args).items()},
        "environment": env, "loadavg_end": C._loadavg(), "reference": ref_info, "notes": notes,
        "decimation": configs[key_c1][0].decimation, "compiled_options": base, "matched_options": matched,
        "reference_options": ref_kw, "reference_literal_options": ref_full_kw,
        "times_s": times, "median_s": med, "cpu": cpu, "ratios": ratios, "crb_cost_s": {"median_paired": crb_cost, "min_difference": crb_cost_min},
        "agreement": agree, "threads_bit_identical": same, "complex64_threads_bit_identical": same64,
        "complex64_vs_complex128": {"max_abs_dtheta_deg": d64_theta, "max_abs_dv_r": d64_v,
                                    "cpis_within_1e-6_deg": n_close,
                                    "rms_ratio_theta0_v_r": [float(acc64[0]), float(acc64[1])]},
        "detection": {k: {"complete": detect[k], "worst_abs_dtheta_deg": worst[k][0],
                          "worst_abs_dv_r": worst[k][1]} for k in estimator_keys},
        "stretch_music": {"bound": args.stretch_music_ratio, "met": stretch}, "issue_goals": issue_goals,
        "checks": checks.items, "passed": checks.passed,
    })
    return rc


if __name__ == "__main__":
    _args = parse()
    for _k in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[_k] = str(_args.blas_threads)  # before NumPy is imported
    sys.exit(main(_args))

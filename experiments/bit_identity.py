"""Before/after check of a behaviour-preserving change: every estimate of a fixed set of CPIs, bit for bit.

    python experiments/bit_identity.py dump  before.json     # on the old build
    python experiments/bit_identity.py dump  after.json      # on the new build
    python experiments/bit_identity.py compare before.json after.json

CPIs: the Table-1 scene (4 targets) and the Exp.-2 pair (-10 dB, off grid), 3 seeds each, estimated with the
engineered default (multi-beam 10 deg and broadside), the explicit paper-exact options (decimation 1, no
thinning, no search stream, no backfitting, no joint refinement), the Direct-4D search on a small grid, the
automatic target count, and profile="paper" (fixed and automatic count; skipped by builds without it). Floats are stored by ``float.hex`` so the comparison is exact.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

import dsrsic_cpp as ds
from dsrsic_cpp import scenarios

EXACT = {"decimation": 1, "max_thinning_loss_db": 0.0, "search_decimation": 1, "backfit_cycles": 0,
         "joint_refine": "off"}


def _configs():
    small = ds.SearchGrid(ds.Grid(0.0, 30.0, 31), ds.Grid(-0.2, 0.2, 3), ds.Grid(1000.0, 5000.0, 41),
                          ds.Grid(0.0, 0.0, 1))
    return {
        "engineered_beams10": ({"beam_spacing_deg": 10.0}, None, 0),
        "engineered_broadside": ({}, None, 0),
        "engineered_auto_count": ({"beam_spacing_deg": 10.0}, None, None),
        "exact_beams10": ({"beam_spacing_deg": 10.0, **EXACT}, None, 0),
        "exact_norefine": ({"beam_spacing_deg": 10.0, "refine": False, **EXACT}, None, 0),
        "direct4d_small": ({"search": "direct4d", "decimation": 25}, small, 0),
        "paper_beams10": ({"profile": "paper", "beam_spacing_deg": 10.0}, None, 0),
        "paper_auto_count": ({"profile": "paper", "beam_spacing_deg": 10.0}, None, None),
    }


def _scenes():
    ula, sampling = scenarios.reference_array()
    out = []
    for seed in range(3):
        rng = np.random.default_rng(100 + seed)
        out.append(("table1", seed, scenarios.table1(1.0, rng), 4))
        rng = np.random.default_rng(200 + seed)
        out.append(("exp2", seed, scenarios.exp2(-10.0, 1.0, rng, offgrid=True), 2))
    return ula, sampling, out


def _hex(x) -> list[str]:
    return [float(v).hex() for v in x]


def dump(path: str) -> None:
    ula, sampling, scenes = _scenes()
    record = {}
    for cname, (opts, grid, count) in _configs().items():
        try:
            est = ds.Estimator(ula, sampling, grid, n_threads=1, **opts)
        except TypeError:  # a build before profile="paper"
            print(f"skipped {cname}: not supported by this build")
            continue
        for sname, seed, truth, n in scenes:
            if cname == "direct4d_small" and sname != "exp2":
                continue
            X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=1000 + seed)
            r = est.estimate(X, n_targets=None if count is None else n)
            rows = []
            for t in r.targets:
                rows.append(_hex([t.theta0_deg, t.omega_e, t.v_r, t.a_r, t.amplitude.real, t.amplitude.imag,
                                  t.peak, t.residual_energy, t.detection_statistic, t.crb.theta0_deg])
                            + [list(t.grid_index), t.refine_iterations])
            record[f"{cname}/{sname}/{seed}"] = {"targets": rows, "residual": float(r.residual_energy).hex(),
                                                  "noise": float(r.noise_power).hex()}
    with open(path, "w", encoding="utf-8") as f:
        json.dump(record, f, indent=0)
    print(f"wrote {len(record)} estimates to {path}")


def compare(a: str, b: str) -> int:
    with open(a, encoding="utf-8") as f:
        ra = json.load(f)
    with open(b, encoding="utf-8") as f:
        rb = json.load(f)
    names = ("theta0_deg", "omega_e", "v_r", "a_r", "re(amplitude)", "im(amplitude)", "peak", "residual_energy",
             "detection_statistic", "crb.theta0_deg", "grid_index", "refine_iterations")
    bad = {}
    for k in ra:
        if k not in rb:
            bad[k] = {"missing"}
            continue
        fields = {"count"} if len(ra[k]["targets"]) != len(rb[k]["targets"]) else set()
        for ta, tb in zip(ra[k]["targets"], rb[k]["targets"]):
            fields |= {names[i] for i, (x, y) in enumerate(zip(ta, tb)) if x != y}
        fields |= {f for f in ("residual", "noise") if ra[k][f] != rb[k][f]}
        if fields:
            bad[k] = fields
    new = [k for k in rb if k not in ra]
    print(f"{len(ra)} estimates compared: {len(ra) - len(bad)} bit-identical, {len(bad)} differ"
          f"{f'; {len(new)} only in {b}' if new else ''}")
    for k, fields in bad.items():
        print(f"  {k}: {', '.join(sorted(fields))}")
    return 1 if bad else 0


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    d = sub.add_parser("dump")
    d.add_argument("path")
    c = sub.add_parser("compare")
    c.add_argument("before")
    c.add_argument("after")
    args = p.parse_args()
    if args.cmd == "dump":
        dump(args.path)
        return 0
    return compare(args.before, args.after)


if __name__ == "__main__":
    sys.exit(main())

"""Regenerate the PNGs of docs/recordings.md (and the README's one) from a simulated Table-1 recording.

    .venv/bin/python docs/img/make_recordings_figures.py

Writes a 10-CPI Table-1 SigMF recording to a temporary directory with ``dsrsic simulate``, diagnoses CPI 0
(multi-beam 10 deg, 4 targets) and draws the radial map, the spatial spectra and estimates vs truth. For the
stream figure it writes a 40-CPI recording of two targets whose parameters step from CPI to CPI (target A
theta0 -20 -> 20 deg, v_r 3000 -> 1000 m/s; target B 40 -> 30 deg, -2000 -> -1500 m/s; -5 and -10 dB; each
CPI simulated on its own with t = 0 at its start) and streams it with 2 targets per CPI.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import dsrsic_cpp as ds  # noqa: E402
from dsrsic_cpp import diagnostics, io, plot, scenarios, stream  # noqa: E402

HERE = Path(__file__).resolve().parent


def _moving_stream():
    import numpy as np

    ula, sampling = scenarios.reference_array()
    n = 40
    truth = []
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "moving.sigmf-meta"
        with io.SigMFWriter(path, ula.n_sensors, sampling.fs, ula.spacing, ula.wavelength) as w:
            for i in range(n):
                f = i / (n - 1)
                tg = [ds.Target(-20 + 40 * f, 0.05, 3000 - 2000 * f, 0.0, scenarios.amplitude_for_snr(-5, phase=i)),
                      ds.Target(40 - 10 * f, -0.05, -2000 + 500 * f, 0.0, scenarios.amplitude_for_snr(-10))]
                truth.append((i * sampling.duration, tg))
                w.write(ds.simulate(ula, sampling, tg, noise_power=1.0, seed=100 + i))
        est = ds.Estimator(ula, sampling, beam_spacing_deg=10.0)
        results = list(stream.stream(io.read(path), est, n_targets=2))
    assert np.all([len(r.targets) == 2 for _, r in results])
    return truth, results


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        rec_path = Path(tmp) / "table1.sigmf-meta"
        subprocess.run([sys.executable, "-m", "dsrsic_cpp.cli", "simulate", "--scenario", "table1", "--n-cpis",
                        "10", "--seed", "11", "--out", str(rec_path)], check=True)
        with open(str(rec_path) + ".truth.json") as f:
            truth = json.load(f)
        rec = io.read(rec_path)
        ula, sampling = scenarios.reference_array()
        est = ds.Estimator(ula, sampling, beam_spacing_deg=10.0)
        X = rec.block(0, sampling.n_snapshots)
        res0 = est.estimate(X, n_targets=4)
    true = [[ds.Target(t["theta0_deg"], t["omega_e"], t["v_r"], t["a_r"], complex(*t["amplitude"]))
             for t in c["targets"]] for c in truth["cpis"]]
    dg = diagnostics.diagnose(est, X, res0)
    plot.radial_map(dg, path=HERE / "radial_map.png", title="Table 1, CPI 0: Step-1 radial map (max over a_r)")
    plot.spatial_spectra(dg, truth=true[0], path=HERE / "spatial_spectra.png",
                         title="Table 1, CPI 0: compensated spatial spectrum per extracted target")
    plot.estimates_vs_truth(res0, true[0], path=HERE / "estimates_vs_truth.png",
                            title="Table 1, CPI 0: estimates vs truth")
    moving, tracks = _moving_stream()
    plot.stream_tracks(tracks, truth=moving, path=HERE / "stream_tracks.png",
                       title="40-CPI recording, two moving targets: theta0 and v_r vs time")
    print("wrote", *sorted(p.name for p in HERE.glob("*.png")))


if __name__ == "__main__":
    main()

"""The dsrsic command line: simulate -> estimate acceptance (Table 1, SigMF and npz), output formats, plots,
and every bad file and bad flag answered by one line ``dsrsic: error: ...`` with exit status 2."""

from __future__ import annotations

import csv
import io as _stdio
import json
import subprocess
import sys

import numpy as np
import pytest

import dsrsic_cpp as ds
from dsrsic_cpp import io

pytest.importorskip("sigmf")


def run(*args, cwd=None, check_ok=True):
    p = subprocess.run([sys.executable, "-m", "dsrsic_cpp.cli", *map(str, args)], capture_output=True, text=True,
                       cwd=cwd, timeout=600)
    if check_ok:
        assert p.returncode == 0, p.stderr
    return p


class _Done:
    def __init__(self, returncode, stdout, stderr):
        self.returncode, self.stdout, self.stderr = returncode, stdout, stderr


def run_inproc(capsys, *args):
    """``main()`` in this process (same code path as the console script, without the interpreter start-up)."""
    from dsrsic_cpp import cli

    capsys.readouterr()
    code = cli.main([str(a) for a in args])
    out = capsys.readouterr()
    return _Done(code, out.out, out.err)


def assert_one_line_error(p, match):
    assert p.returncode == 2, (p.returncode, p.stdout, p.stderr)
    lines = p.stderr.strip("\n").split("\n")
    assert len(lines) == 1, p.stderr
    assert lines[0].startswith("dsrsic: error: "), p.stderr
    assert "Traceback" not in p.stderr
    import re

    assert re.search(match, lines[0]), lines[0]


@pytest.fixture(scope="module")
def table1_files(tmp_path_factory):
    d = tmp_path_factory.mktemp("table1")
    out = {}
    for name in ("rec.sigmf-meta", "rec.npz"):
        run("simulate", "--scenario", "table1", "--n-cpis", 3, "--seed", 5, "--out", d / name)
        out[name] = d / name
    return out


def _truth(path):
    with open(str(path) + ".truth.json") as f:
        return json.load(f)


@pytest.mark.parametrize("name", ["rec.sigmf-meta", "rec.npz"])
def test_acceptance_table1_csv_matches_truth(table1_files, name):
    path = table1_files[name]
    p = run("estimate", path, "--n-targets", 4, "--beam-spacing", 10, "--format", "csv")
    rows = list(csv.DictReader(_stdio.StringIO(p.stdout)))
    assert len(rows) == 12
    truth = _truth(path)
    assert truth["scenario"] == "table1" and len(truth["cpis"]) == 3
    for c in truth["cpis"]:
        est = [r for r in rows if int(r["cpi"]) == c["cpi"]]
        assert len(est) == 4
        assert float(est[0]["t_start_s"]) == pytest.approx(c["t_start"], abs=1e-12)
        for t in c["targets"]:  # nearest estimate in (theta0, v_r)
            e = min(est, key=lambda r: abs(float(r["theta0_deg"]) - t["theta0_deg"])
                    + abs(float(r["v_r"]) - t["v_r"]) / 100)
            assert abs(float(e["theta0_deg"]) - t["theta0_deg"]) <= 0.2
            assert abs(float(e["v_r"]) - t["v_r"]) <= 10.0
            assert abs(float(e["power_db"]) - t["snr_db"]) <= 1.5  # |alpha|^2 in dB, noise power 1
            assert float(e["crb_theta0_deg"]) > 0 and float(e["crb_v_r"]) > 0


def test_sigmf_and_npz_give_the_same_table(table1_files):
    a = run("estimate", table1_files["rec.sigmf-meta"], "--n-targets", 4, "--format", "json").stdout
    b = run("estimate", table1_files["rec.npz"], "--n-targets", 4, "--format", "json").stdout
    ra, rb = json.loads(a), json.loads(b)
    assert len(ra) == len(rb) == 12
    # cf32 on disk vs complex128 in the npz: same CPIs up to float32 rounding
    for x, y in zip(ra, rb):
        assert abs(x["theta0_deg"] - y["theta0_deg"]) < 1e-3 and abs(x["v_r"] - y["v_r"]) < 0.05


def test_table_format_plot_and_out(table1_files, tmp_path):
    png, out = tmp_path / "tracks.png", tmp_path / "est.txt"
    p = run("estimate", table1_files["rec.sigmf-meta"], "--n-targets", "auto", "--reference", "centre",
            "--plot", png, "--out", out, "--threads", 1, "--cpi", 25000, "--hop", 25000)
    assert p.stdout == ""
    text = out.read_text().splitlines()
    assert text[0].split()[:3] == ["cpi", "t_start", "s"]
    assert len(text) >= 1 + 3 * 4  # automatic count finds at least the four targets per CPI
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 5000


def test_simulate_scenarios_and_truth(tmp_path):
    for scen, extra in (("exp2", ["--snr", -5]), ("exp6", ["--gap", 20]), ("exp7", [])):
        f = tmp_path / f"{scen}.npz"
        run("simulate", "--scenario", scen, "--n-cpis", 2, "--out", f, *extra)
        rec = io.read(f)
        assert (rec.n_sensors, rec.n_snapshots, rec.fs) == (16, 50000, 25e6)
        t = _truth(f)
        assert len(t["cpis"]) == 2 and t["scenario"] == scen
    t6 = _truth(tmp_path / "exp6.npz")["cpis"][0]["targets"]
    assert [round(x["snr_db"], 6) for x in t6] == [10.0, -10.0]
    t7 = _truth(tmp_path / "exp7.npz")["cpis"]
    assert all(-60 <= c["targets"][0]["theta0_deg"] <= 60 for c in t7)


def test_simulate_ci16_round_trip(tmp_path):
    f = tmp_path / "i.sigmf-meta"
    run("simulate", "--scenario", "exp2", "--n-cpis", 1, "--datatype", "ci16_le", "--scale", 100, "--out", f)
    rec = io.read(f)
    assert rec.datatype == "ci16_le"
    x = rec.block(0, 1000)
    assert np.array_equal(x, np.round(x)) and np.abs(x).max() > 50  # integers as stored, not rescaled


def test_help_has_examples():
    for cmd in ("simulate", "estimate"):
        p = run(cmd, "--help")
        assert "examples:" in p.stdout and f"dsrsic {cmd}" in p.stdout


def test_bench_runs():
    p = run("bench", "--repeats", 1)
    assert "estimate(), 1 thread(s)" in p.stdout and "CPIs/s" in p.stdout


def test_debug_shows_the_traceback(tmp_path):
    p = run("estimate", tmp_path / "missing.npz", "--debug", check_ok=False)
    assert p.returncode != 0 and "Traceback" in p.stderr


# ---------------------------------------------------------------------------------------------------------
# Bad files: one line, exit 2
# ---------------------------------------------------------------------------------------------------------

@pytest.fixture
def small_sigmf(tmp_path, rng):
    X = rng.standard_normal((4, 6000)) + 1j * rng.standard_normal((4, 6000))
    f = tmp_path / "s.sigmf-meta"
    io.write_sigmf(f, X, 2e6, 0.1, 0.2)
    return f


def _edit_meta(f, fn):
    doc = json.loads(f.read_text())
    fn(doc)
    doc["global"].pop("core:sha512", None)
    f.write_text(json.dumps(doc))


def test_bad_file_missing(tmp_path):
    assert_one_line_error(run("estimate", tmp_path / "none.sigmf-meta", check_ok=False), "no such file")
    assert_one_line_error(run("estimate", tmp_path / "none.npz", check_ok=False), "no such file")


def test_bad_file_truncated(small_sigmf):
    data = small_sigmf.with_name("s.sigmf-data")
    data.write_bytes(data.read_bytes()[:-5])
    assert_one_line_error(run("estimate", small_sigmf, check_ok=False), "not a multiple of core:num_channels")


def test_bad_file_shorter_than_one_cpi(small_sigmf):
    assert_one_line_error(run("estimate", small_sigmf, "--cpi", 7000, check_ok=False),
                          "longer than the recording")


def test_huge_cpi_is_refused_before_allocating(tmp_path, capsys):
    """A 2 GiB recording (a sparse file: no disk used) read as one CPI would need a 2 GiB buffer."""
    data = tmp_path / "big.sigmf-data"
    with open(data, "wb") as f:
        f.truncate(2 * 2**30)
    (tmp_path / "big.sigmf-meta").write_text(json.dumps({
        "global": {"core:datatype": "cf32_le", "core:sample_rate": 25e6, "core:num_channels": 16,
                   "core:version": "1.2.0", "dsrsic:spacing": 0.1},
        "captures": [{"core:sample_start": 0, "core:frequency": 1.5e9}], "annotations": []}))
    n = 2 * 2**30 // (16 * 8)
    assert_one_line_error(run_inproc(capsys, "estimate", tmp_path / "big.sigmf-meta", "--cpi", n), "GiB buffer")


def test_bad_file_wrong_dtype(tmp_path, rng):
    f = tmp_path / "real.npy"
    np.save(f, rng.standard_normal((4, 4000)))
    assert_one_line_error(run("estimate", f, "--fs", 2e6, "--spacing", 0.1, "--wavelength", 0.2, check_ok=False),
                          "expected complex64 or complex128 samples")
    g = tmp_path / "u.sigmf-meta"
    io.write_sigmf(g, np.ones((2, 100)), 2e6, 0.1, 0.2)
    _edit_meta(g, lambda d: d["global"].update({"core:datatype": "ru8"}))
    assert_one_line_error(run("estimate", g, check_ok=False), "core:datatype 'ru8' not supported")


def test_bad_file_wrong_channel_count(small_sigmf, tmp_path, rng):
    assert_one_line_error(run("estimate", small_sigmf, "--n-sensors", 8, check_ok=False),
                          "4 channel.*--n-sensors 8.*wrong channel count")
    _edit_meta(small_sigmf, lambda d: d["global"].update({"core:num_channels": 7}))  # 24000 values
    assert_one_line_error(run("estimate", small_sigmf, check_ok=False), "wrong channel count")
    one = tmp_path / "one.npz"
    io.write_npz(one, rng.standard_normal((1, 5000)) + 0j, 2e6, 0.1, 0.2)
    assert_one_line_error(run("estimate", one, check_ok=False), "needs an array of >= 2 channels")
    assert_one_line_error(run("estimate", one, "--channels", "0,1", check_ok=False), "out of range")


def test_bad_file_no_sample_rate(small_sigmf):
    _edit_meta(small_sigmf, lambda d: d["global"].pop("core:sample_rate"))
    assert_one_line_error(run("estimate", small_sigmf, check_ok=False), "fs: not in the recording")
    assert run("estimate", small_sigmf, "--fs", 2e6, "--n-targets", 1).returncode == 0


def test_bad_file_no_spacing(tmp_path, rng):
    f = tmp_path / "x.npy"
    np.save(f, rng.standard_normal((4, 4000)) + 0j)
    assert_one_line_error(run("estimate", f, "--fs", 2e6, "--wavelength", 0.2, check_ok=False),
                          "spacing: not in the recording")


def test_bad_file_nan(tmp_path, rng):
    X = rng.standard_normal((4, 6000)) + 1j * rng.standard_normal((4, 6000))
    X[2, 4500] = np.inf
    f = tmp_path / "n.npz"
    np.savez(f, X=X, fs=2e6, spacing=0.1, wavelength=0.2)  # write_npz would refuse it
    assert_one_line_error(run("estimate", f, "--n-targets", 1, check_ok=False),
                          r"CPI 2 \(t = 0.002 s\) contains NaN or Inf")


def test_bad_file_not_a_recording(tmp_path):
    f = tmp_path / "junk.sigmf-meta"
    f.write_text("{]")
    f.with_name("junk.sigmf-data").write_bytes(b"\0" * 80)
    assert_one_line_error(run("estimate", f, check_ok=False), "not valid JSON")
    g = tmp_path / "junk.npz"
    g.write_bytes(b"PK\x03\x04garbage")
    assert_one_line_error(run("estimate", g, check_ok=False), "not a valid .npz")
    assert_one_line_error(run("estimate", tmp_path / "x.wav", check_ok=False), "unknown format")


# ---------------------------------------------------------------------------------------------------------
# Bad flags: one line, exit 2
# ---------------------------------------------------------------------------------------------------------

@pytest.mark.parametrize(("flags", "match"), [
    (["--n-targets", "-1"], "--n-targets: expected an integer >= 0"),
    (["--n-targets", "four"], "--n-targets"),
    (["--beam-spacing", "0"], "--beam-spacing: expected a finite number > 0"),
    (["--beam-spacing", "wide"], "--beam-spacing"),
    (["--grid", "theta=-60:60"], "theta: expected lo:hi:n"),
    (["--grid", "phi=0:1:2"], "KEY in theta, omega, v, a"),
    (["--grid", "v=100:-100:5"], "lo <= hi"),
    (["--grid", "theta=-60:60:0"], "n >= 1"),
    (["--fs=-2e6"], "--fs: expected a finite number > 0"),
    (["--n-sensors", "1"], "--n-sensors: expected an integer >= 2"),
    (["--fs", "nan"], "--fs"),
    (["--spacing", "x"], "--spacing"),
    (["--wavelength", "0"], "--wavelength"),
    (["--cpi", "0"], "--cpi: expected an integer >= 1"),
    (["--hop", "1.5"], "--hop"),
    (["--reference", "end"], "--reference: invalid choice"),
    (["--format", "xml"], "--format: invalid choice"),
    (["--threads", "-1"], "--threads"),
    (["--batch", "0"], "--batch"),
    (["--jobs", "0"], "--jobs"),
    (["--jobs", "2", "--scheduler", "tcp://127.0.0.1:1"], "give one of them"),
    (["--channels", "a,b"], "--channels"),
    (["--channels", "0,0,1,2"], "distinct"),
    (["--plot", "x.jpg"], "--plot: expected a file name ending in .png"),
    (["--grid", "v=-8000:8000:1000000"], "at most 100001"),
    (["--grid", "v=-8000:8000:100001,a=-100:100:101"], "map has .* cells"),
    (["--beam-spacing", "1e-6"], "map has .* cells"),
    (["--threads", "100000"], "more than 4 x"),
    (["--jobs", "100000"], "more than 4 x"),
    (["--out", "/nonexistent/dir/x.csv"], "--out: directory"),
    (["--grid", "theta=10:20:11", "--n-targets", "1", "--cpi", "3000", "--hop", "3000", "--bogus"],
     "unrecognized arguments: --bogus"),
])
def test_bad_estimate_flags(capsys, small_sigmf, flags, match):
    assert_one_line_error(run_inproc(capsys, "estimate", small_sigmf, *flags), match)


def test_bad_flag_in_a_real_process(small_sigmf):
    """The exit status and stderr of the console entry point itself (the rest run main() in-process)."""
    assert_one_line_error(run("estimate", small_sigmf, "--n-targets", "-3", check_ok=False), "--n-targets")
    assert_one_line_error(run("simulate", "--scenario", "nope", "--out", "a.npz", check_ok=False), "--scenario")


@pytest.mark.parametrize(("flags", "match"), [
    (["--scenario", "exp9", "--out", "a.npz"], "--scenario: invalid choice"),
    (["--scenario", "table1"], "the following arguments are required: --out"),
    (["--scenario", "table1", "--snr", "3", "--out", "a.npz"], "--snr: the table1 scenario"),
    (["--scenario", "exp2", "--gap", "3", "--out", "a.npz"], "--gap: only for --scenario exp6"),
    (["--scenario", "exp2", "--n-cpis", "0", "--out", "a.npz"], "--n-cpis: expected an integer >= 1"),
    (["--scenario", "exp2", "--out", "a.wav"], "--out: expected a file name ending in"),
    (["--scenario", "exp2", "--out", "/nonexistent/a.npz"], "--out: directory"),
    (["--scenario", "exp2", "--datatype", "ci16_le", "--out", "a.sigmf-meta"], "--scale: needed"),
    (["--scenario", "exp2", "--n-cpis", "1000", "--out", "a.npz"], "limit 2 GiB"),
    (["--scenario", "exp2", "--snr", "inf", "--out", "a.npz"], "--snr: expected a finite number"),
])
def test_bad_simulate_flags(capsys, tmp_path, monkeypatch, flags, match):
    monkeypatch.chdir(tmp_path)
    assert_one_line_error(run_inproc(capsys, "simulate", *flags), match)


def test_bad_command(capsys):
    assert_one_line_error(run_inproc(capsys, "reproduce-all"), "invalid choice")
    assert_one_line_error(run_inproc(capsys), "required")


def test_estimate_matches_library(tmp_path, rng):
    """The CLI row values are the library's Result fields (no re-computation in the front end)."""
    from conftest import small_setup

    ula, sampling = small_setup(K=2000)
    X = ds.simulate(ula, sampling, [ds.Target(12.0, 0.0, 1500.0, 0.0, 4.0)], seed=3)
    f = tmp_path / "one.npz"
    io.write_npz(f, X, sampling.fs, ula.spacing, ula.wavelength)
    rows = json.loads(run("estimate", f, "--n-targets", 1, "--beam-spacing", "none", "--format", "json").stdout)
    r = ds.Estimator(ula, sampling, beam_spacing_deg=None).estimate(X, 1).targets[0]
    assert len(rows) == 1
    assert rows[0]["theta0_deg"] == r.theta0_deg and rows[0]["v_r"] == r.v_r
    assert rows[0]["detection_statistic"] == r.detection_statistic

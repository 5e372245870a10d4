"""Ctrl-C (issue 12): SIGINT stops any long call within about a second with KeyboardInterrupt.

Each case runs in a subprocess: it starts a long call on the main thread, a timer thread sends SIGINT to
the process ~0.5 s later, and the call must end with KeyboardInterrupt soon after the signal (the library
polls dsrsic/detail/interrupt.hpp at its outer loop boundaries; the bindings' hook runs the signal handler).
The child then shows the objects are still usable: the same call again is interrupted only by a second
signal (the stop flag was cleared), and a short call completes with the right answer. Without the hook the
call runs for minutes and the subprocess timeout fails the test.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import pytest

# Latency allowed between the signal and the KeyboardInterrupt [s] (the library stops within ~20 ms; the
# margin is for a loaded CI machine).
MAX_LATENCY_S = 1.5

CHILD = textwrap.dedent(r"""
    import json, os, signal, sys, threading, time
    import numpy as np
    import dsrsic_cpp as ds

    case = sys.argv[1]
    ula, sampling = ds.ULA(16, 0.1, 0.2), ds.Sampling(25e6, 25000)
    truth = ds.Target(10.0, 0.1, 1500.0)
    X = ds.simulate(ula, sampling, [truth], noise_power=1.0, seed=1)
    big = ds.SearchGrid(ds.Grid(-90, 90, 721), ds.Grid(-0.5, 0.5, 5), ds.Grid(-8000, 8000, 641),
                        ds.Grid(-100, 100, 3))
    if case == "direct4d":  # ~7e6 grid points x 16 x 1000: minutes
        est = ds.Estimator(ula, sampling, big, search="direct4d", decimation=25, n_threads=2)
        call = lambda: est.estimate(X, n_targets=1)
    elif case == "batch":
        est = ds.Estimator(ula, sampling, big, search="direct4d", decimation=25, n_threads=2)
        XB = np.stack([X] * 4)
        call = lambda: est.estimate_batch(XB, n_targets=1)
    elif case == "backfit":  # 3 targets x 20000 cycles of refinements
        est = ds.Estimator(ula, sampling, backfit_cycles=20000, joint_refine="off")
        call = lambda: est.estimate(X, n_targets=3)
    elif case == "simulate":  # 2000 targets x 16 x 250000 samples
        long_s = ds.Sampling(25e6, 250000)
        many = [ds.Target(float(t), 0.0, 10.0 * i) for i, t in enumerate(np.linspace(-60, 60, 2000))]
        call = lambda: ds.simulate(ula, long_s, many, noise_power=1.0, seed=2)
    elif case == "crb":  # 256 targets: 32640 pairs x 16 sensors x 8000 snapshots of cross moments
        s8 = ds.Sampling(8e6, 8000)
        many = [ds.Target(float(t), 0.0, 30.0 * i) for i, t in enumerate(np.linspace(-60, 60, 256))]
        call = lambda: ds.crb(ula, s8, many, noise_power=1.0)
    elif case == "methods":  # MUSIC on a 2^24-point theta grid
        fine = ds.SearchGrid(theta0_deg=ds.Grid(-90.0, 90.0, 2**24))
        est = ds.methods.create("music", ula, sampling, fine)
        call = lambda: est.estimate(X, n_targets=1)
    else:
        raise SystemExit("unknown case " + case)

    def interrupted_after(delay):
        sent = {}
        def fire():
            sent["t"] = time.perf_counter()
            os.kill(os.getpid(), signal.SIGINT)
        t0 = time.perf_counter()
        timer = threading.Timer(delay, fire)
        timer.start()
        try:
            call()
            kind = "finished"
        except KeyboardInterrupt:
            kind = "KeyboardInterrupt"
        except BaseException as e:  # reported, the test fails on it
            kind = type(e).__name__ + ": " + str(e)
        t1 = time.perf_counter()
        timer.join()
        return {"kind": kind, "ran": t1 - t0, "latency": t1 - sent.get("t", t1)}

    first = interrupted_after(0.5)
    second = interrupted_after(0.3)
    # a short call on a fresh estimator completes normally afterwards
    quick = ds.Estimator(ula, sampling, beam_spacing_deg=10.0).estimate(X, n_targets=1).targets[0]
    print(json.dumps({"first": first, "second": second, "theta": quick.theta0_deg, "v_r": quick.v_r}))
""")


@pytest.mark.parametrize("case", ["direct4d", "batch", "backfit", "simulate", "crb", "methods"])
def test_sigint_stops_a_long_call(case):
    proc = subprocess.run([sys.executable, "-c", CHILD, case], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    for name, delay in (("first", 0.5), ("second", 0.3)):
        run = out[name]
        assert run["kind"] == "KeyboardInterrupt", (name, run)
        assert run["latency"] < MAX_LATENCY_S, (name, run)
        # the second call ran until its own signal: the first stop did not leave the flag up
        assert run["ran"] >= delay - 0.05, (name, run)
    assert abs(out["theta"] - 10.0) < 0.05 and abs(out["v_r"] - 1500.0) < 1.0, out


REENTRANT_CHILD = textwrap.dedent(r"""
    import signal, sys
    import numpy as np
    import dsrsic_cpp as ds
    from dsrsic_cpp import scenarios

    ula, sampling = scenarios.reference_array()
    est = ds.Estimator(ula, sampling, beam_spacing_deg=10.0)
    X = ds.simulate(ula, sampling, scenarios.table1(), seed=3)
    small_ula, small_smp = ds.ULA(7, 0.1, 0.2), ds.Sampling(1e6, 1999)
    small = ds.Estimator(small_ula, small_smp)
    Xs = ds.simulate(small_ula, small_smp, [ds.Target(-20.0, 0.0, -900.0)], noise_power=0.5, seed=4)
    want_small = small.estimate(Xs, 1)
    want = est.estimate(X, 4)
    nested = []

    def handler(signum, frame):  # runs inside the outer call's interrupt poll, on the same thread
        nested.append(small.estimate(Xs, 1) == want_small)

    signal.signal(signal.SIGALRM, handler)
    signal.setitimer(signal.ITIMER_REAL, 0.003, 0.003)
    same = [est.estimate(X, 4) == want for _ in range(300)]
    signal.setitimer(signal.ITIMER_REAL, 0, 0)
    print(len(nested), all(nested), all(same))
""")


def test_estimate_from_a_signal_handler_inside_an_estimate():
    """A signal handler that the interrupt poll runs (PyErr_CheckSignals) may call estimate on the thread
    whose estimate is running: the outer call keeps its working data (estimator.cpp, WorkingData), so both
    give the results of plain calls."""
    out = subprocess.run([sys.executable, "-c", REENTRANT_CHILD], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    n_nested, nested_ok, outer_ok = out.stdout.split()
    assert int(n_nested) >= 3, out.stdout  # the handler ran inside some of the 300 outer calls
    assert nested_ok == "True" and outer_ok == "True", out.stdout

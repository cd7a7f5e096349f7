"""The GIL is released during runs (threads overlap), and Ctrl-C stops a long run cleanly."""

import os
import signal
import threading
import time

import pytest

import retarder

SINE = {"kind": "sine", "offset": 0.5, "amplitude": 0.3, "omega_rad_s": 20.0, "phase_rad": 0.0}


def _long(examples, duration_s):
    """A valve driven by a sine: about 0.6 ms of computing per simulated second."""
    return dict(
        scenario=examples / "valve-step.toml",
        overrides={"simulation.duration_s": duration_s, "simulation.output_interval_s": 1.0, "control.current_a": SINE},
        rows=False,
    )


def test_two_python_threads_run_at_the_same_time(examples):
    spans = {}

    def work(k):
        t0 = time.perf_counter()
        r = retarder.simulate(**_long(examples, 300))
        spans[k] = (t0, time.perf_counter(), r.summary["end_time_s"])

    threads = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    (a0, a1, ea), (b0, b1, eb) = spans[0], spans[1]
    assert ea == eb == 300
    # Holding the GIL, the second call could only start when the first returned: the runs'
    # intervals would not overlap. Released, they overlap by most of their length.
    overlap = min(a1, b1) - max(a0, b0)
    assert overlap > 0.5 * min(a1 - a0, b1 - b0)


@pytest.fixture
def ctrl_c():
    """Python's own Ctrl-C handler for the test: a runner started in the background (a shell's
    `cmd &`) ignores SIGINT, and Python then installs no KeyboardInterrupt handler at all."""
    if threading.current_thread() is not threading.main_thread():
        pytest.skip("signals reach the main thread only")
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, before)


def test_ctrl_c_stops_a_long_run_and_the_next_run_works(examples, ctrl_c):
    # 2e5 simulated seconds take minutes; the interrupt comes after 0.3 s. Had the run not been
    # stopped, simulate would return normally and the KeyboardInterrupt would land later.
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            retarder.simulate(**_long(examples, 2e5))
    finally:
        timer.cancel()
    r = retarder.simulate(examples / "valve-step.toml")
    assert r.summary["end_time_s"] == 10


def test_ctrl_c_stops_a_sweep(examples, ctrl_c):
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    kw = _long(examples, 2e4)
    try:
        with pytest.raises(KeyboardInterrupt):
            retarder.sweep(kw["scenario"], {"valve.coulomb_friction_n": [0.01, 0.02, 0.03, 0.04]}, threads=2, overrides=kw["overrides"])
    finally:
        timer.cancel()

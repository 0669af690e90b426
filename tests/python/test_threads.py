"""The GIL is released while meshing; Ctrl-C stops a run with KeyboardInterrupt."""

import _thread
import signal
import threading
import time

import pytest

import rdmesh

# A run of some seconds on this machine (the torus at 0.15% of its diagonal: ~200k vertices).
LONG = dict(name="torus", size=0.0015)


def test_another_python_thread_runs_while_meshing():
    ticks = []
    done = threading.Event()

    def work():
        rdmesh.implicit("torus", size=0.004, threads=1)
        done.set()

    t = threading.Thread(target=work)
    start = time.perf_counter()
    t.start()
    while not done.is_set():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    t.join()
    elapsed = time.perf_counter() - start
    assert elapsed > 0.1, "the run was too short to tell"
    # With the GIL held by the mesher this loop would tick only before and after the run;
    # released, it ticks about every millisecond throughout (a loaded machine sleeps longer:
    # 15% of that is asked).
    assert len(ticks) > 0.15 * elapsed / 0.001
    gaps = [b - a for a, b in zip(ticks, ticks[1:])]
    assert max(gaps) < 0.5 * elapsed


def test_two_runs_at_once_give_their_own_results():
    out = {}

    def work(name):
        out[name] = rdmesh.implicit(name, size=0.02)

    threads = [threading.Thread(target=work, args=(n,)) for n in ("torus", "sphere")]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert out["torus"].report["input"]["source"] == "implicit:torus"
    assert out["sphere"].report["input"]["source"] == "implicit:sphere"


@pytest.mark.parametrize("interrupt", [
    _thread.interrupt_main,
    lambda: signal.raise_signal(signal.SIGINT),
], ids=["interrupt_main", "raise_signal"])
def test_ctrl_c_stops_the_run(interrupt):
    timer = threading.Timer(0.5, interrupt)
    start = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            rdmesh.implicit(LONG["name"], size=LONG["size"], threads=1)
    finally:
        timer.cancel()
    stopped = time.perf_counter() - start
    assert stopped < 3.0, f"took {stopped:.1f} s to stop"
    # The module still works afterwards.
    assert rdmesh.implicit("sphere", size=0.05).converged

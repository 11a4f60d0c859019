"""The solves release the GIL: two simulations in two Python threads take clearly less than
twice one, and Python keeps running in the main thread while a solve runs in another. Wall-clock
measurements within one run, on a machine of at least 2 cores; the ratio is the best of eight
attempts, as another process may take a core for a moment, each against two processes as the
control of what the machine gives at that moment."""

import subprocess
import threading
import time

import pytest

import stallflutter as sf
from conftest import CLI, case_path

CASE = sf.load_case(case_path("stall-flutter-lco.toml"))
# run(60.0) by the command line.
COMMAND = [CLI, "simulate", case_path("stall-flutter-lco.toml"), "--speed", "12", "--duration", "60", "--no-early-stop"]


def run(duration_s: float) -> None:
    # The stall-flutter cycle, not stopped once it settles: about 2 ms of wall time per simulated
    # second with CVODE, long against a thread's start-up (tens of microseconds).
    sf.simulate(CASE, 12.0, duration_s=duration_s, no_early_stop=True, history=False)


def elapsed(work) -> float:
    start = time.perf_counter()
    work()
    return time.perf_counter() - start


def two_in_threads() -> None:
    threads = [threading.Thread(target=run, args=(60.0,)) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()


def two_processes() -> None:
    """The same two runs as two `stallflutter simulate` processes: the control, how much of a
    second core the machine gives right now."""
    processes = [subprocess.Popen(COMMAND, stdout=subprocess.DEVNULL) for _ in range(2)]
    assert all(p.wait() == 0 for p in processes)


def one_process() -> None:
    subprocess.run(COMMAND, stdout=subprocess.DEVNULL, check=True)


def test_two_simulations_in_two_threads_take_clearly_less_than_twice_one():
    run(60.0)  # warm-up: numpy imported, the module's pages in
    attempts = []
    for _ in range(8):
        threads = elapsed(two_in_threads) / elapsed(lambda: run(60.0))
        # A held GIL runs the two one after the other: a ratio of 2 or more; released, about 1
        # on 2 idle cores (1.2 to 1.4 measured on this machine while others compiled).
        if threads < 1.6:
            return
        processes = elapsed(two_processes) / elapsed(one_process)
        # As parallel as two processes were just now: the machine, not the GIL, set the ratio.
        if threads < processes + 0.25:
            return
        attempts.append((threads, processes))
    # The machine is shared: when the others' work leaves this test less than a second core,
    # two processes take twice one as well, and the ratio says nothing about the GIL (the
    # test below still does).
    if all(processes >= 1.6 for _, processes in attempts):
        pytest.skip(f"no second core free now: two processes took {min(p for _, p in attempts):.2f} times one")
    raise AssertionError(f"two threads took {min(t for t, _ in attempts):.2f} times one run, "
                         f"while two processes took down to {min(p for _, p in attempts):.2f} (attempts {attempts})")


def test_python_runs_in_another_thread_while_a_simulation_solves():
    solve = threading.Thread(target=run, args=(300.0,))  # about half a second
    start = time.perf_counter()
    solve.start()
    last, longest_pause = start, 0.0
    while solve.is_alive():
        now = time.perf_counter()
        longest_pause = max(longest_pause, now - last)
        last = now
    solve.join()
    total = time.perf_counter() - start
    # Held, the GIL would stop this loop for the whole solve (its pause about the total); the
    # interpreter's switch interval is 5 ms, a busy machine's scheduling pauses tens of ms.
    assert longest_pause < 0.25 * total, f"the main thread paused {longest_pause:.3f} s of {total:.3f} s"

"""The solves release the GIL: two simulations in two Python threads take clearly less than
twice one. Wall-clock ratios within one run, on a machine of at least 2 cores; the best of three
attempts, as another process may take a core for a moment."""

import threading
import time

import stallflutter as sf
from conftest import case_path

# A run of about half a second (the stall-flutter cycle for 60 s of simulated time, not stopped once
# it settles): long against the threads' start-up, and two fit the test's time.
CASE = sf.load_case(case_path("stall-flutter-lco.toml"))


def one_run() -> None:
    sf.simulate(CASE, 12.0, duration_s=60.0, no_early_stop=True, history=False)


def elapsed(work) -> float:
    start = time.perf_counter()
    work()
    return time.perf_counter() - start


def two_in_threads() -> None:
    threads = [threading.Thread(target=one_run) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()


def test_two_simulations_in_two_threads_take_clearly_less_than_twice_one():
    one_run()  # warm-up: page in the module and the case
    ratios = []
    for _ in range(3):
        single = elapsed(one_run)
        ratios.append(elapsed(two_in_threads) / single)
        # Held GIL: the two runs one after the other, ratio about 2; released: about 1 on 2 cores.
        if ratios[-1] < 1.6:
            return
    raise AssertionError(f"two threads took {min(ratios):.2f} times one run (best of {ratios}); expected < 1.6")

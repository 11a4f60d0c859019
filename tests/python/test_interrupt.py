"""Ctrl-C and the progress callback: a long solve stops on SIGINT with KeyboardInterrupt, not
minutes later, and the module works on afterwards; a stopped study leaves only whole rows, which
resume completes; progress is reported on the calling thread; an exception from the callback
stops the solve and is raised."""

import os
import signal
import threading
import time

import pytest

import stallflutter as sf
from conftest import case_path

LCO = case_path("stall-flutter-lco.toml")

# A run of 2000 simulated seconds that does not stop early takes minutes (about 40 ms per
# simulated second on this machine); stopping it takes one poll (0.05 s) and at most 2000
# integrator steps (a few ms). The bound leaves a loaded machine a wide margin and still fails
# at once if the signal is not handled before the run ends.
LONG_RUN_S = 2000.0
STOPS_WITHIN_S = 3.0
# A case whose runs never settle (a cycle-to-cycle change of 1e-15 is below rounding), so that
# they run for the whole LONG_RUN_S.
NEVER_SETTLES = {"simulation.duration_s": LONG_RUN_S, "simulation.settle_tolerance": 1e-15}


def interrupt_after(delay_s: float) -> threading.Timer:
    """SIGINT to this process after delay_s, as Ctrl-C in a terminal sends it."""
    timer = threading.Timer(delay_s, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    return timer


def test_ctrl_c_stops_a_long_simulation_with_keyboard_interrupt():
    case = sf.load_case(LCO)
    timer = interrupt_after(0.5)
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        sf.simulate(case, 14.0, duration_s=LONG_RUN_S, no_early_stop=True, history=False)
    elapsed = time.monotonic() - start
    timer.join()
    assert elapsed < 0.5 + STOPS_WITHIN_S, elapsed
    # The module is usable afterwards: the next run is the same as ever.
    assert sf.simulate(case, 14.0, history=False).outcome == "limit_cycle"


def test_ctrl_c_stops_a_sweep_and_its_runs_not_yet_started():
    case = sf.load_case(LCO, NEVER_SETTLES)
    timer = interrupt_after(0.5)
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        sf.sweep(case, (12, 16, 40), threads=2)  # 40 runs of 2000 s on 2 threads: about an hour
    timer.join()
    assert time.monotonic() - start < 0.5 + STOPS_WITHIN_S


def test_ctrl_c_stops_a_command_run_through_the_command_line_code():
    timer = interrupt_after(0.5)
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        sf.crosscheck(sf.load_case(LCO, NEVER_SETTLES), 14.0)
    timer.join()
    assert time.monotonic() - start < 0.5 + STOPS_WITHIN_S


def test_a_study_stopped_by_ctrl_c_leaves_whole_rows_and_resumes_to_the_uninterrupted_file(tmp_path):
    study = tmp_path / "study.toml"
    shipped = open(case_path("study-stall-flutter.toml"), encoding="utf-8").read()
    study.write_text(shipped.replace('case = "stall-flutter-lco.toml"', f'case = "{LCO}"'))
    sf.study(str(study), out=str(tmp_path / "whole.csv"), threads=2)

    out = tmp_path / "stopped.csv"
    timer = interrupt_after(0.5)  # the 64 samples take about 2 s on 2 threads
    with pytest.raises(KeyboardInterrupt):
        sf.study(str(study), out=str(out), threads=2)
    timer.join()
    part = tmp_path / "stopped.csv.part"
    assert not out.exists() and part.exists()
    rows = part.read_text().splitlines()
    assert 2 < len(rows) < 2 + 64 and part.read_text().endswith("\n")  # whole rows, some missing
    sf.study(str(study), out=str(out), threads=2, resume=True)
    assert out.read_bytes() == (tmp_path / "whole.csv").read_bytes() and not part.exists()


def test_progress_is_reported_on_the_calling_thread_as_the_run_goes():
    seen = []
    caller = threading.get_ident()

    def progress(t_s, duration_s):
        assert threading.get_ident() == caller
        seen.append((t_s, duration_s))

    sf.simulate(sf.load_case(LCO), 14.0, duration_s=30.0, no_early_stop=True, history=False, progress=progress)
    assert seen, "no progress reported over a run of about a second"
    times = [t for t, _ in seen]
    assert times == sorted(times) and all(0.0 <= t <= 30.0 and d == 30.0 for t, d in seen)


def test_sweep_progress_counts_the_runs():
    seen = []
    sf.sweep(sf.load_case(LCO), (8, 17, 6), threads=2, progress=lambda done, total: seen.append((done, total)))
    assert seen and seen[-1] == (6.0, 6.0)
    assert [d for d, _ in seen] == sorted(d for d, _ in seen)


def test_an_exception_from_the_progress_callback_stops_the_run_and_is_raised():
    class Enough(Exception):
        pass

    def progress(t_s, duration_s):
        if t_s > 1.0:
            raise Enough()

    start = time.monotonic()
    with pytest.raises(Enough):
        sf.simulate(sf.load_case(LCO), 14.0, duration_s=LONG_RUN_S, no_early_stop=True, history=False,
                    progress=progress)
    assert time.monotonic() - start < STOPS_WITHIN_S + 2.0

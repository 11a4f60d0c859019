"""The Python module's overhead (issue 13's performance goals), measured in one run so that the
machine's load is the same for both sides of each ratio:

1. ``simulate`` from Python (history included, copied into numpy arrays) against the same
   library calls from C++ (bench/python_reference_bench.cpp): goal at most 5 % more.
2. A 100-speed ``sweep`` from Python against the command line's (``stallflutter sweep --json``,
   its process start included): goal within 5 %.

Each side is timed in alternating rounds; the ratio is of the medians.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_overhead.py [BUILD_DIR]
"""

import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

import stallflutter as sf

ROOT = Path(__file__).resolve().parents[1]
BUILD = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "build"
CASE = str(ROOT / "cases" / "stall-flutter-lco.toml")
ROUNDS = 5


def cpp_simulate_ms() -> float:
    done = subprocess.run([str(BUILD / "bench" / "python_reference_bench"), "--benchmark_format=json",
                           "--benchmark_min_time=2"], capture_output=True, text=True, check=True)
    return json.loads(done.stdout)["benchmarks"][0]["real_time"]


def python_simulate_ms(case, repeats: int = 40) -> float:
    sf.simulate(case, 14.0)  # warm
    start = time.perf_counter()
    for _ in range(repeats):
        run = sf.simulate(case, 14.0)
    assert run.outcome == "limit_cycle" and run.history["t_s"].size > 1000
    return (time.perf_counter() - start) / repeats * 1e3


def cli_sweep_s() -> float:
    start = time.perf_counter()
    subprocess.run([str(BUILD / "apps" / "stallflutter"), "sweep", CASE, "--speeds", "8:20:100", "--json"],
                   capture_output=True, check=True)
    return time.perf_counter() - start


def python_sweep_s(case) -> float:
    start = time.perf_counter()
    result = sf.sweep(case, (8, 20, 100))
    assert len(result.rows) == 100
    return time.perf_counter() - start


def main() -> None:
    case = sf.load_case(CASE)
    cpp, py, cli, pys = [], [], [], []
    for _ in range(ROUNDS):
        cpp.append(cpp_simulate_ms())
        py.append(python_simulate_ms(case))
        cli.append(cli_sweep_s())
        pys.append(python_sweep_s(case))
    ratio_simulate = statistics.median(py) / statistics.median(cpp)
    ratio_sweep = statistics.median(pys) / statistics.median(cli)
    print(f"simulate, 14 m/s with history and stability: C++ {', '.join(f'{t:.2f}' for t in cpp)} ms; "
          f"Python {', '.join(f'{t:.2f}' for t in py)} ms; ratio of medians {ratio_simulate:.3f} (goal <= 1.05)")
    print(f"sweep 8:20:100: command line {', '.join(f'{t:.3f}' for t in cli)} s; "
          f"Python {', '.join(f'{t:.3f}' for t in pys)} s; ratio of medians {ratio_sweep:.3f} (goal <= 1.05)")


if __name__ == "__main__":
    main()

"""The Python examples (examples/python/) run and write their figures: PNG files of a plausible
size, and the fit's printed coefficients are those docs/identification.md documents."""

import os
import subprocess
import sys

import pytest

from conftest import SOURCE_DIR

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def run_example(name: str, out) -> str:
    done = subprocess.run([sys.executable, str(SOURCE_DIR / "examples" / "python" / name), str(out)],
                          capture_output=True, text=True, check=False, env=dict(os.environ, MPLBACKEND="Agg"))
    assert done.returncode == 0, done.stderr
    data = out.read_bytes()
    # A figure with axes, lines and text is tens of kilobytes; an empty canvas is a few.
    assert data.startswith(PNG_MAGIC) and len(data) > 20_000, len(data)
    return done.stdout


def test_the_bifurcation_diagram_example_writes_its_figure(tmp_path):
    run_example("bifurcation_diagram.py", tmp_path / "diagram.png")


def test_the_mcalister_fit_example_writes_its_figure_with_the_documented_coefficients(tmp_path):
    printed = run_example("mcalister_fit.py", tmp_path / "fit.png")
    # docs/identification.md, the McAlister fit: r10 0.479, r20 0.244, r30 -3.96.
    for text in ("converged", "r10 = 0.479", "r20 = 0.244", "r30 = -3.96"):
        assert text in printed, printed


@pytest.mark.parametrize("name", ["bifurcation_diagram.py", "mcalister_fit.py"])
def test_each_example_says_how_to_run_it(name):
    text = (SOURCE_DIR / "examples" / "python" / name).read_text()
    assert "PYTHONPATH=build/python /usr/bin/python3 examples/python/" + name in text

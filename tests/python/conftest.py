"""Shared by the module's tests: the built command line and the shipped cases.

ctest (tests/CMakeLists.txt) sets PYTHONPATH to build/python, STALLFLUTTER_CLI to the built
`stallflutter` and STALLFLUTTER_SOURCE_DIR to the checkout.
"""

import json
import os
import subprocess
from pathlib import Path

import pytest

SOURCE_DIR = Path(os.environ.get("STALLFLUTTER_SOURCE_DIR", Path(__file__).resolve().parents[2]))
CLI = os.environ.get("STALLFLUTTER_CLI", str(SOURCE_DIR / "build" / "apps" / "stallflutter"))


def case_path(name: str) -> str:
    """A shipped case file (cases/NAME)."""
    return str(SOURCE_DIR / "cases" / name)


class CommandLine:
    """The built `stallflutter` program, run by subprocess."""

    def run(self, *args: str) -> subprocess.CompletedProcess:
        return subprocess.run([CLI, *args], capture_output=True, text=True, check=False)

    def json(self, *args: str) -> dict:
        """The --json object of a command that succeeds."""
        done = self.run(*args, "--json")
        assert done.returncode == 0, done.stderr
        return json.loads(done.stdout)

    def error(self, *args: str) -> tuple:
        """(exit code, the one-line message after "error: ") of a command that fails."""
        done = self.run(*args)
        assert done.returncode != 0, done.stdout
        first = done.stderr.splitlines()[0]
        assert first.startswith("error: "), done.stderr
        return done.returncode, first[len("error: "):]


@pytest.fixture(scope="session")
def cli() -> CommandLine:
    return CommandLine()

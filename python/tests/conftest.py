"""Shared fixtures: the bundled cases and the mdle command of the same build."""

import os
import pathlib
import shutil
import subprocess

import pytest

CASES = pathlib.Path(os.environ.get("MDLE_CASES_DIR", pathlib.Path(__file__).parents[2] / "cases"))


def mdle_cli() -> str:
    """The `mdle` command built with this package (CTest sets MDLE_CLI)."""
    exe = os.environ.get("MDLE_CLI") or shutil.which("mdle")
    if not exe:
        pytest.skip("the mdle command is not built (set MDLE_CLI)")
    return exe


def run_cli(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    return subprocess.run([mdle_cli(), *map(str, args)], capture_output=True, text=True, check=check)


@pytest.fixture
def cases() -> pathlib.Path:
    return CASES

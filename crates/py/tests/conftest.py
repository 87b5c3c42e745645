"""Shared fixtures of the package's tests (pytest, from the repository root or here)."""

import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
DATA = ROOT / "crates" / "sim" / "data"


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def run_scenario():
    """The `run_scenario` example's binary: `FRTA_RUN_SCENARIO`, or one that cargo built."""
    given = os.environ.get("FRTA_RUN_SCENARIO")
    if given:
        return given
    for profile in ("release", "debug"):
        p = ROOT / "target" / profile / "examples" / "run_scenario"
        if p.exists():
            return str(p)
    why = "no run_scenario binary: set FRTA_RUN_SCENARIO or `cargo build --examples`"
    if os.environ.get("FRTA_REQUIRE_PYTHON") == "1":
        pytest.fail(why)
    pytest.skip(why)

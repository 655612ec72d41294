"""Shared fixtures: the CLI binary the expected values come from (``TRACTIVE_BIN``, set by
crates/tractive-cli/tests/python.rs; else ``tractive`` on PATH), and a CLI runner."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest


def _binary() -> str | None:
    return os.environ.get("TRACTIVE_BIN") or shutil.which("tractive")


@pytest.fixture(scope="session")
def tractive_bin() -> str:
    b = _binary()
    if b is None:
        if os.environ.get("TRACTIVE_REQUIRE_PYTHON"):
            pytest.fail("TRACTIVE_REQUIRE_PYTHON is set but no tractive binary (TRACTIVE_BIN or PATH)")
        pytest.skip("no tractive binary: set TRACTIVE_BIN or put `tractive` on PATH")
    return b


class Cli:
    """Runs the CLI; ``run(...)`` returns the completed process."""

    def __init__(self, binary: str) -> None:
        self.binary = binary

    def run(self, *args: str, check: bool = True) -> subprocess.CompletedProcess[str]:
        p = subprocess.run([self.binary, *args], capture_output=True, text=True)
        if check and p.returncode != 0:
            raise AssertionError(f"tractive {' '.join(args)}: exit {p.returncode}\n{p.stdout}\n{p.stderr}")
        return p

    def run_out(self, tmp: Path, *args: str) -> Path:
        """``tractive run ARGS --out tmp/run`` and the folder."""
        out = tmp / "run"
        self.run("run", *args, "--out", str(out))
        return out

    def summary(self, tmp: Path, *args: str) -> dict:
        return json.loads((self.run_out(tmp, *args) / "summary.json").read_text())


@pytest.fixture(scope="session")
def cli(tractive_bin: str) -> Cli:
    return Cli(tractive_bin)

"""Shared helpers of the package's tests."""

import json
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def cli():
    """Runs the ``oodwatch`` binary named by OODWATCH_BIN (scripts/test.sh sets it)
    and returns its JSON output; skips, saying why, when it is not set."""
    binary = os.environ.get("OODWATCH_BIN")
    if not binary:
        pytest.skip("OODWATCH_BIN is not set: the comparison with the command line is skipped")
    if not Path(binary).is_file():
        pytest.fail(f"OODWATCH_BIN={binary} is not a file")

    def run(*args):
        out = subprocess.run(
            [binary, *args, "--format", "json"], check=True, capture_output=True, text=True
        )
        return json.loads(out.stdout)

    return run

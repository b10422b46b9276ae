"""Run a snippet of Python in a fresh interpreter on this checkout's ``src`` (nothing else on
the path), for tests of what an import loads."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"


def run_python(code: str) -> str:
    """``code``'s standard output, stripped (a non-zero exit raises)."""
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        check=True,
        env={"PYTHONPATH": str(SRC), "PATH": ""},
    )
    return out.stdout.strip()

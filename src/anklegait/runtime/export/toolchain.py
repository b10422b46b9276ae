"""Compilers for the exported C: the machine's ``gcc`` and the GNU Arm toolchain.

The Arm toolchain (``arm-none-eabi-gcc`` 13.2.1) is fetched by
``scripts/fetch_arm_toolchain.sh`` into ``<venv>/arm-toolchain`` when ``make`` creates the
virtual environment. :func:`arm_toolchain` looks, in order, at ``$ANKLEGAIT_ARM_TOOLCHAIN``,
``<sys.prefix>/arm-toolchain`` (the running venv) and ``arm-none-eabi-gcc`` on ``PATH``.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

from anklegait.errors import AnkleGaitError

#: Host flags of the export's compile test (the issue's), plus position-independent code.
HOST_FLAGS: tuple[str, ...] = (
    "-std=c99",
    "-O2",
    "-Wall",
    "-Wextra",
    "-Werror",
    "-shared",
    "-fPIC",
)
#: Cortex-M4F flags (STM32F427: FPv4-SP, hard-float ABI), freestanding, stack usage report.
M4F_FLAGS: tuple[str, ...] = (
    "-std=c99",
    "-mcpu=cortex-m4",
    "-mthumb",
    "-mfpu=fpv4-sp-d16",
    "-mfloat-abi=hard",
    "-O2",
    "-ffreestanding",
    "-fno-math-errno",
    "-fstack-usage",
    "-Wall",
    "-Wextra",
    "-Werror",
)
FETCH_HINT = (
    "run scripts/fetch_arm_toolchain.sh PYTHON DEST (make does it when it creates .venv) "
    "or set ANKLEGAIT_ARM_TOOLCHAIN to the toolchain folder"
)


class ToolchainError(AnkleGaitError):
    """A compiler is missing or a compile/link step failed (the message has its output)."""


def host_gcc() -> str:
    """Path of the machine's C compiler (``$CC`` or ``gcc``)."""
    cc = os.environ.get("CC", "gcc")
    path = shutil.which(cc)
    if path is None:
        raise ToolchainError(f"CC: no C compiler {cc!r} on PATH (install gcc)")
    return path


def arm_toolchain() -> Path | None:
    """The Arm toolchain's ``bin`` folder, or None when it is not installed."""
    candidates = []
    env = os.environ.get("ANKLEGAIT_ARM_TOOLCHAIN")
    if env:
        candidates.append(Path(env) / "bin")
    candidates.append(Path(sys.prefix) / "arm-toolchain" / "bin")
    found = shutil.which("arm-none-eabi-gcc")
    if found:
        candidates.append(Path(found).parent)
    for c in candidates:
        if (c / "arm-none-eabi-gcc").is_file() and os.access(c / "arm-none-eabi-gcc", os.X_OK):
            return c
    return None


def require_arm_toolchain() -> Path:
    """:func:`arm_toolchain` or a :class:`ToolchainError` saying how to install it."""
    found = arm_toolchain()
    if found is None:
        raise ToolchainError(f"arm-none-eabi-gcc: GNU Arm toolchain not found; {FETCH_HINT}")
    return found


def run_tool(cmd: list[str], cwd: Path | None = None) -> str:
    """Run a compiler/linker; raise :class:`ToolchainError` with its output on failure."""
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise ToolchainError(
            f"{Path(cmd[0]).name}: failed ({proc.returncode}): {' '.join(cmd)}\n"
            f"{(proc.stdout + proc.stderr)[:4000]}"
        )
    return proc.stdout + proc.stderr

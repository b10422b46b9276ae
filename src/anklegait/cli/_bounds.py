"""The command line's one check of numeric options, before any work starts.

Every ``float`` option must be finite (``nan``, ``inf`` and ``1e999`` are refused), and every
numeric option listed in :data:`BOUNDS` (by flag, or by ``"command flag"`` where one command
differs) must lie in its range. A value outside it is a usage error naming the option:
``error: --rate-hz: must be in [10, 2000], got 0.0`` and exit status 2, with no output
written. :func:`install` puts the check on every option of the built command tree;
``tests/cli/test_bounds.py`` holds every numeric option of every command to an entry here.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from typer._click.exceptions import BadParameter


def _num(x: float) -> str:
    """``x`` as written in a range: whole numbers without a decimal point or exponent."""
    return str(int(x)) if float(x).is_integer() else f"{x:g}"


@dataclass(frozen=True)
class Bound:
    """``lo`` < value (``lo`` <= value when ``lo_inclusive``) and value <= ``hi``."""

    lo: float
    hi: float
    lo_inclusive: bool = True

    def text(self) -> str:
        """The range as the error states it."""
        return f"{'[' if self.lo_inclusive else '('}{_num(self.lo)}, {_num(self.hi)}]"

    def holds(self, value: float) -> bool:
        """Whether ``value`` is in the range."""
        low_ok = value >= self.lo if self.lo_inclusive else value > self.lo
        return low_ok and value <= self.hi


def _pos(hi: float) -> Bound:
    """(0, ``hi``]."""
    return Bound(0.0, hi, lo_inclusive=False)


def _count(lo: int = 1, hi: int = 1_000_000) -> Bound:
    return Bound(lo, hi)


MM = _pos(1000.0)  # a spring dimension (mm)
TORQUE = _pos(1000.0)  # Nm

#: Ranges by flag, and by ``"command flag"`` where a command's option means something else.
BOUNDS: dict[str, Bound] = {
    # seeds and counts
    "--seed": _count(0, 2**32 - 1),
    "--workers": _count(1, 1024),
    "--threads": _count(1, 1024),
    "--epochs": _count(1, 100_000),
    "--width": _count(1, 4096),
    "--folds": _count(2, 1000),
    "--repeats": _count(1, 1000),
    "--cycles": _count(1, 100_000),
    "--samples": _count(1, 10_000_000),
    "--m4f-samples": _count(1, 10_000_000),
    "--refine": _count(0, 10_000),
    "--verify": _count(0, 10_000),
    "--subjects": _count(1, 10_000),
    "--calibrate-iterations": _count(0, 1000),
    "--n-arms": _count(1, 64),
    "--layers": _count(1, 64),
    "--solid-layers": _count(1, 64),
    "--stack-springs": _count(1, 64),
    "--springs": _count(1, 64),
    "--baud": _count(1200, 12_000_000),
    "--rt-priority": _count(1, 99),
    "--port": _count(0, 65535),  # TCP (0: any free port)
    # times and rates
    "--rate-hz": _pos(100_000.0),
    "data synth --rate-hz": Bound(10.0, 2000.0),
    "--rate": _pos(10_000.0),
    "--duration": _pos(86_400.0),
    "--duration-s": _pos(86_400.0),
    "--history-s": _pos(60.0),
    "--shank-mean-tau-s": _pos(3600.0),
    "--speed-tau-s": _pos(3600.0),
    "--stale-after-s": _pos(60.0),
    "--imu-stale-ms": _pos(50.0),
    "--lowpass-hz": _pos(500.0),
    # the body and the device
    "--speed": _pos(12.0),
    "--body-mass": _pos(300.0),
    "--kt": _pos(10.0),
    "--replay-noise": Bound(0.0, 20.0),
    "--stiffness": _pos(1e6),
    "--max-angle": _pos(90.0),
    "--max-rate": _pos(5000.0),
    "--on": _pos(1e5),
    "--off": _pos(1e5),
    "--ankle-shank-coupling": Bound(-10.0, 10.0),
    "--event-phase-weight": Bound(0.0, 1.0),
    "--guard-tail": Bound(0.0, 1.0),
    # the spring
    "--mesh-mm": _pos(100.0),
    "--solid-mesh-mm": _pos(100.0),
    "--verify-mesh-mm": _pos(100.0),
    "--torque-nm": TORQUE,
    "--r-outer-mm": MM,
    "--t-inner-mm": MM,
    "--l-mm": MM,
    "--d-mm": MM,
    "--window-mm": MM,
    "--bore-radius-mm": MM,
    "--ring-mm": MM,
    "--thickness-mm": MM,
    "--fillet-mm": Bound(0.0, 1000.0),
    "--root-mm": MM,
    "--min-safety-factor": _pos(100.0),
    "--max-outer-diameter-mm": MM,
    "--max-stack-axial-mm": MM,
    "--max-tries": _count(1, 1000),
    "--dedicated-samples": _count(1, 10_000),
    "--dedicated-refine": _count(0, 10_000),
    "--refine-steps": _count(0, 8),
    "--target-k-nm-per-deg": _pos(1000.0),
    "--max-stress-fraction": Bound(0.0, 1.0, lo_inclusive=False),
}


def bound_for(command: str, flag: str) -> Bound | None:
    """The range of ``flag`` in ``command`` (e.g. ``"data synth"``), if any."""
    return BOUNDS.get(f"{command} {flag}", BOUNDS.get(flag))


def numeric_kind(param: Any) -> type | None:
    """``float`` or ``int`` for a numeric option (a list of them too), else None."""
    desc = getattr(param, "type_descriptor", None)
    if desc is None:
        return None
    ann = desc.validation_annotation
    for kind in (float, int):
        if ann is kind or str(ann) in (f"list[{kind.__name__}]", f"{kind.__name__} | None"):
            return kind
    return None


def _values(value: Any) -> Iterator[Any]:
    if isinstance(value, list | tuple):
        yield from value
    elif value is not None:
        yield value


def _checker(flag: str, kind: type, bound: Bound | None, inner: Any) -> Any:
    def check(ctx: Any, param: Any, value: Any) -> Any:
        for v in _values(value):
            if isinstance(v, bool):
                continue
            if kind is float and not math.isfinite(v):
                raise BadParameter(f"must be a finite number, got {v}", ctx, param, flag)
            if bound is not None and not bound.holds(v):
                raise BadParameter(f"must be in {bound.text()}, got {v}", ctx, param, flag)
        return inner(ctx, param, value) if inner is not None else value

    return check


def walk(command: Any, path: tuple[str, ...] = ()) -> Iterator[tuple[str, Any]]:
    """Every (command path, parameter) of a built command tree."""
    subs = getattr(command, "commands", None)
    if subs:
        for name, sub in subs.items():
            yield from walk(sub, (*path, name))
        return
    for param in command.params:
        yield " ".join(path), param


def install(root: Any) -> Any:
    """Put the check on every numeric option of the command tree ``root``; return it."""
    for command, param in walk(root):
        kind = numeric_kind(param)
        if kind is None or not param.opts:
            continue
        flag = param.opts[0]
        param.callback = _checker(flag, kind, bound_for(command, flag), param.callback)
    return root

"""Soft real-time scheduling for the loop (Linux ``SCHED_FIFO``), opt-in.

On the prosthesis' controller the loop should not wait behind other programs: with
``--rt-priority N`` the loop's thread (and the simulated devices' process) run under
``SCHED_FIFO`` at priority N, so the kernel runs them as soon as they wake. The loop sleeps
between ticks (under 1 ms of CPU per 10 ms tick), so this costs other programs little. It
needs ``CAP_SYS_NICE`` (root or a configured limit); without it the loop runs normally and the
summary says ``realtime: false``. The previous policy is restored when the loop ends.
"""

from __future__ import annotations

import os
from collections.abc import Callable

from anklegait.errors import ParameterError


def set_realtime(priority: int) -> Callable[[], None] | None:
    """SCHED_FIFO at ``priority`` (1-99) for the calling thread; return a restorer, or None
    when the OS refuses (no permission, not Linux)."""
    if not 1 <= priority <= 99:
        raise ParameterError(f"--rt-priority: {priority} is not in 1-99")
    try:
        old_policy = os.sched_getscheduler(0)
        old_param = os.sched_getparam(0)
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    except (AttributeError, OSError):
        return None

    def restore() -> None:
        os.sched_setscheduler(0, old_policy, old_param)

    return restore

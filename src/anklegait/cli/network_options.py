"""The network flags of ``train`` and ``cv``, written once.

:func:`network_options` gives a command ``--arch --epochs --width --history-s --signals
--shank-mean-tau-s`` and hands it one :class:`NetworkOptions` (``network``), whose
:meth:`NetworkOptions.estimator` builds the network through the package's one factory
(:func:`anklegait.models.estimator.network_estimator`); a bad value is one ``error:`` line.
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable
from dataclasses import dataclass, fields
from typing import Any

import typer

from anklegait.models.archs import ARCHS, DEFAULT_ARCH


@dataclass(frozen=True)
class NetworkOptions:
    """The network's command-line flags (None keeps the architecture's documented default).

    arch: ``ours`` or ``paper``; epochs, width: training epochs and hidden units;
    history_s: the causal input history (s); signals: ``sagittal`` or ``all``;
    shank_mean_tau_s: time constant (s) of the optional shank-mean input (0: off).
    """

    arch: str = DEFAULT_ARCH
    epochs: int | None = None
    width: int | None = None
    history_s: float | None = None
    signals: str | None = None
    shank_mean_tau_s: float | None = None

    def estimator(self, seed: int, threads: int | None = 1, progress: bool = False) -> Any:
        """A ``NetworkEstimator`` of these flags (a bad one raises ``typer.BadParameter``)."""
        if self.arch not in ARCHS:
            msg = f"{self.arch!r} is not one of {', '.join(ARCHS)}"
            raise typer.BadParameter(msg, param_hint="--arch")
        from anklegait.models.estimator import network_estimator

        flags = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "arch"}
        try:
            return network_estimator(
                self.arch, seed=seed, threads=threads, progress=progress, **flags
            )
        except ValueError as exc:
            raise typer.BadParameter(str(exc)) from exc


_HELP = {
    "arch": f"Architecture: {', '.join(ARCHS)}.",
    "epochs": "Epochs (default: the arch's).",
    "width": "Hidden width (default: the arch's).",
    "history_s": "Input history (s).",
    "signals": "Input signals: sagittal | all (default: the arch's).",
    "shank_mean_tau_s": "Add the causal mean of the shank angle with this time constant (s) "
    "as an input (0: off, the default).",
}
_TYPES: dict[str, Any] = {
    "arch": str,
    "epochs": int | None,
    "width": int | None,
    "history_s": float | None,
    "signals": str | None,
    "shank_mean_tau_s": float | None,
}


def _parameters() -> list[inspect.Parameter]:
    out = []
    for f in fields(NetworkOptions):
        flag = "--" + f.name.replace("_", "-")
        option = typer.Option(f.default, flag, help=_HELP[f.name])
        out.append(
            inspect.Parameter(
                f.name, inspect.Parameter.KEYWORD_ONLY, default=option, annotation=_TYPES[f.name]
            )
        )
    return out


def network_options(func: Callable[..., None]) -> Callable[..., None]:
    """Give a command the network flags; it receives them as ``network: NetworkOptions``."""
    sig = inspect.signature(func)
    own = [p for p in sig.parameters.values() if p.name != "network"]
    extra = _parameters()
    names = [p.name for p in extra]

    @functools.wraps(func)
    def command(**values: Any) -> None:
        net = NetworkOptions(**{name: values.pop(name) for name in names})
        func(network=net, **values)

    command.__signature__ = sig.replace(parameters=own + extra)  # type: ignore[attr-defined]
    hints = {k: v for k, v in func.__annotations__.items() if k != "network"}
    command.__annotations__ = {**hints, **{p.name: p.annotation for p in extra}}
    return command

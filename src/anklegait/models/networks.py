"""The two-stage networks: the seed paper's MLP (``paper``) and our own (``ours``).

Both map IMU inputs to a *middle* output (phase, speed) and from it to a *final* output
(ankle angle, ankle angular velocity), trained end to end on middle + final losses.

``paper`` (seed Table 2): six instantaneous IMU signals -> 6 FC+ReLU hidden layers -> middle
(p %, v m/s) -> 6 FC+ReLU hidden layers -> final (alpha deg, alpha-dot deg/s); MSE on middle
plus final in physical units (as the paper's reported losses imply); Adam lr 1e-2, weight
decay 1e-2, 200 epochs, batch 512. The width is not given by the paper (see
``docs/research/defaults.md``).

``ours``: a causal 0.4 s history of the shank's sagittal angle and rate; phase as (cos, sin)
so the loss wraps around; standardised targets so alpha-dot's large numbers do not drown the
others; the phase rate
(%/s) as an extra middle output; stage 2 sees the IMU window as well as the middle outputs and
predicts alpha, alpha-dot and d(alpha)/d(phase), and alpha-dot is the mean of the direct
estimate and d(alpha)/d(phase) x phase rate.
"""

from __future__ import annotations

import numbers
from dataclasses import asdict, dataclass, fields, replace
from typing import Any

import numpy as np
import pandas as pd
import torch
from numpy.typing import NDArray
from torch import Tensor, nn

from anklegait.errors import ParameterError
from anklegait.models.archs import ARCHS, DEFAULT_ARCH, SIGNAL_SETS, TARGETS
from anklegait.models.features import Normalizer, phase_rate_pct_s
from anklegait.streaming.windows import WindowSpec


@dataclass(frozen=True)
class NetConfig:
    """Everything that defines a network and its training (stored in a model folder).

    The field defaults are the ``ours`` architecture's documented defaults (``OURS`` is
    ``NetConfig()``); :data:`PAPER` holds the seed paper's. Start from one of them and
    change fields with :func:`dataclasses.replace` or :func:`default_config`.

    arch: ``"ours"`` or ``"paper"`` (network and target encoding).
    width, depth: hidden units per layer and hidden layers per stage.
    history_s, step_s: causal input history (s) and the spacing of its taps (s).
    normalize_targets: standardise the training targets (ours) or train in physical units.
    optimizer, lr, weight_decay: ``"adam"`` (L2) or ``"adamw"`` (decoupled), learning rate,
        weight decay.
    epochs, batch_size: training epochs and mini-batch size.
    val_fraction, val_group: share of frames/trials/subjects held out for the
        best-on-validation choice, and which of those is held out whole.
    velocity_mode: ours' ankle velocity: ``"direct"``, ``"chain"`` (d alpha / d phase x
        phase rate) or ``"mean"`` of both.
    signals: input set of :data:`SIGNAL_SETS` (``"all"`` six, ``"sagittal"`` two).
    aug_offset_deg, aug_gain: training-time input perturbation (0: off).
    source_balance: 0..1, how far each source gets equal weight in training (``source``).
    epoch_samples: rows drawn per epoch (0: every row once).
    shank_mean_tau_s: time constant (s) of an extra input, the causal exponential mean of
        the sagittal shank angle (the wearer's inclination over the last strides); 0: off.
    """

    arch: str = DEFAULT_ARCH
    width: int = 192
    depth: int = 2
    history_s: float = 0.4
    step_s: float = 0.04
    normalize_targets: bool = True
    optimizer: str = "adamw"
    lr: float = 3e-3
    weight_decay: float = 1e-4
    epochs: int = 40
    batch_size: int = 512
    val_fraction: float = 0.3
    val_group: str = "trial"
    velocity_mode: str = "mean"
    signals: str = "sagittal"
    aug_offset_deg: float = 0.0
    aug_gain: float = 0.0
    source_balance: float = 1.0
    epoch_samples: int = 60_000
    shank_mean_tau_s: float = 0.0

    def __post_init__(self) -> None:
        if self.arch not in ARCHS:
            raise ParameterError(f"arch must be one of {ARCHS}, got {self.arch!r}")
        for name in ("width", "depth", "epochs", "batch_size", "epoch_samples"):
            value = getattr(self, name)
            if not isinstance(value, numbers.Integral) or isinstance(value, bool):
                raise ParameterError(f"{name} must be an integer, got {value!r}")
        for name in ("width", "depth", "epochs", "batch_size"):
            if getattr(self, name) < 1:
                raise ParameterError(f"{name} must be >= 1, got {getattr(self, name)}")
        if not 0.0 <= self.val_fraction < 1.0:
            raise ParameterError(f"val_fraction must be in [0, 1), got {self.val_fraction}")
        if self.val_group not in ("frame", "trial", "subject"):
            raise ParameterError(f"val_group must be frame|trial|subject, got {self.val_group!r}")
        if self.optimizer not in ("adam", "adamw"):
            raise ParameterError(f"optimizer must be adam|adamw, got {self.optimizer!r}")
        if self.velocity_mode not in ("direct", "chain", "mean"):
            raise ParameterError(
                f"velocity_mode must be direct|chain|mean, got {self.velocity_mode!r}"
            )
        if not 0.0 <= self.source_balance <= 1.0:
            raise ParameterError(f"source_balance must be in [0, 1], got {self.source_balance}")
        if self.epoch_samples < 0:
            raise ParameterError(f"epoch_samples must be >= 0, got {self.epoch_samples}")
        if self.aug_offset_deg < 0 or self.aug_gain < 0:
            raise ParameterError("aug_offset_deg and aug_gain must be >= 0")
        if self.signals not in SIGNAL_SETS:
            raise ParameterError(
                f"signals must be one of {tuple(SIGNAL_SETS)}, got {self.signals!r}"
            )
        self.window  # noqa: B018 - validates the window

    @property
    def window(self) -> WindowSpec:
        """The input window."""
        return WindowSpec(
            self.history_s, self.step_s, SIGNAL_SETS[self.signals], self.shank_mean_tau_s
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return asdict(self)

    @staticmethod
    def from_dict(d: dict[str, Any]) -> NetConfig:
        """Inverse of :meth:`to_dict`; unknown keys are an error."""
        known = {f.name for f in fields(NetConfig)}
        unknown = set(d) - known
        if unknown:
            raise ParameterError(f"unknown config key(s) {sorted(unknown)}")
        return NetConfig(**d)


#: The paper's width (not given there): chosen by the search in ``docs/research/defaults.md``
#: (32/64/128): the widest whose 5-fold x 200-epoch protocol fits 30 min on 2 cores.
PAPER_WIDTH = 32

#: The seed paper's network and training (seed Table 2; the width is ours, see above).
PAPER = NetConfig(
    arch="paper",
    width=PAPER_WIDTH,
    depth=6,
    history_s=0.0,
    normalize_targets=False,
    optimizer="adam",
    lr=1e-2,
    weight_decay=1e-2,
    epochs=200,
    batch_size=512,
    val_group="frame",
    signals="all",
    source_balance=0.0,
    epoch_samples=0,
)
#: Our network's defaults (the field defaults of :class:`NetConfig`).
OURS = NetConfig()
#: The documented defaults per architecture.
ARCH_CONFIGS: dict[str, NetConfig] = {"paper": PAPER, "ours": OURS}


def default_config(arch: str = DEFAULT_ARCH, **overrides: Any) -> NetConfig:
    """The documented defaults of ``arch`` (:data:`ARCH_CONFIGS`) with ``overrides``."""
    base = ARCH_CONFIGS.get(arch)
    if base is None:
        raise ParameterError(f"arch must be one of {ARCHS}, got {arch!r}")
    return replace(base, **overrides)


def mlp(n_in: int, width: int, depth: int) -> nn.Sequential:
    """``depth`` fully connected layers of ``width`` units, each followed by a ReLU."""
    layers: list[nn.Module] = []
    for i in range(depth):
        layers += [nn.Linear(n_in if i == 0 else width, width), nn.ReLU()]
    return nn.Sequential(*layers)


# --------------------------------------------------------------------------- targets

PAPER_TARGETS = TARGETS["paper"]
OURS_TARGETS = TARGETS["ours"]


def encode_targets(arch: str, frame: pd.DataFrame) -> NDArray[np.float64]:
    """The (n, k) training targets of ``arch`` from the label columns (NaN where undefined)."""
    if arch == "paper":
        return frame[list(PAPER_TARGETS)].to_numpy(dtype=float)
    ang = 2.0 * np.pi * frame["phase_pct"].to_numpy(dtype=float) / 100.0
    rate = phase_rate_pct_s(frame)
    vel = frame["ankle_velocity_dps"].to_numpy(dtype=float)
    return np.column_stack(
        [
            np.cos(ang),
            np.sin(ang),
            frame["speed_mps"].to_numpy(dtype=float),
            rate,
            frame["ankle_angle_deg"].to_numpy(dtype=float),
            vel,
            vel / rate,
        ]
    )


def fit_target_normalizer(config: NetConfig, targets: NDArray[np.float64]) -> Normalizer:
    """Standardise targets (ours), except (cos, sin) which stay on the unit circle."""
    norm = Normalizer.fit(targets, identity=not config.normalize_targets)
    if config.arch == "paper":
        return norm
    mean, scale = list(norm.mean), list(norm.scale)
    mean[0:2], scale[0:2] = [0.0, 0.0], [1.0, 1.0]
    return Normalizer(tuple(mean), tuple(scale))


# --------------------------------------------------------------------------- networks


class PaperNet(nn.Module):
    """Seed Table 2: IL - 6 HL - MOL(p, v) - 6 HL - FOL(alpha, alpha-dot)."""

    def __init__(self, n_in: int, width: int, depth: int = 6) -> None:
        super().__init__()
        self.stage1 = nn.Sequential(mlp(n_in, width, depth), nn.Linear(width, 2))
        self.stage2 = nn.Sequential(mlp(2, width, depth), nn.Linear(width, 2))

    def forward(self, x: Tensor) -> tuple[Tensor, Tensor]:
        """Middle (n, 2) and final (n, 2) outputs in target units."""
        mid = self.stage1(x)
        return mid, self.stage2(mid)

    def loss(self, mid: Tensor, final: Tensor, y: Tensor) -> Tensor:
        """MSE on the middle plus MSE on the final outputs."""
        return nn.functional.mse_loss(mid, y[:, :2]) + nn.functional.mse_loss(final, y[:, 2:])


class OursNet(nn.Module):
    """History window -> (cos, sin, v, phase rate) -> with the window -> (alpha, alpha-dot,
    d alpha / d phase); all in standardised target units."""

    def __init__(self, n_in: int, width: int, depth: int, target_norm: Normalizer) -> None:
        super().__init__()
        self.stage1 = nn.Sequential(mlp(n_in, width, depth), nn.Linear(width, 4))
        self.stage2 = nn.Sequential(mlp(n_in + 4, width, depth), nn.Linear(width, 3))
        self.register_buffer("t_mean", torch.tensor(target_norm.mean, dtype=torch.float32))
        self.register_buffer("t_scale", torch.tensor(target_norm.scale, dtype=torch.float32))

    def forward(self, x: Tensor) -> tuple[Tensor, Tensor]:
        """Middle (n, 4) and final (n, 3) outputs."""
        mid = self.stage1(x)
        return mid, self.stage2(torch.cat([x, mid], dim=1))

    def chain_velocity(self, mid: Tensor, final: Tensor) -> Tensor:
        """alpha-dot (standardised) as d alpha / d phase x phase rate."""
        m, s = self.get_buffer("t_mean"), self.get_buffer("t_scale")
        rate = mid[:, 3] * s[3] + m[3]
        slope = final[:, 2] * s[6] + m[6]
        return (slope * rate - m[5]) / s[5]

    def loss(self, mid: Tensor, final: Tensor, y: Tensor) -> Tensor:
        """MSE on middle + final + the chained alpha-dot (all standardised; NaN targets,
        e.g. the ankle of a pseudo-labelled row in personalisation, are left out)."""
        mse = _finite_mse
        return (
            mse(mid, y[:, :4])
            + mse(final, y[:, 4:])
            + mse(self.chain_velocity(mid, final), y[:, 5])
        )


def _finite_mse(pred: Tensor, target: Tensor) -> Tensor:
    """``mse_loss`` over the finite entries of ``target`` (all of them: plain ``mse_loss``)."""
    ok = torch.isfinite(target)
    if bool(ok.all()):
        return nn.functional.mse_loss(pred, target)
    if not bool(ok.any()):
        return (pred * 0.0).sum()
    return nn.functional.mse_loss(pred[ok], target[ok])


def build_network(config: NetConfig, target_norm: Normalizer) -> PaperNet | OursNet:
    """A freshly initialised network for ``config`` (seed torch first)."""
    n_in = config.window.n_inputs
    if config.arch == "paper":
        return PaperNet(n_in, config.width, config.depth)
    return OursNet(n_in, config.width, config.depth, target_norm)


def decode(
    config: NetConfig, net: nn.Module, mid: Tensor, final: Tensor, target_norm: Normalizer
) -> dict[str, NDArray[np.float64]]:
    """Physical predictions (the four label columns) from network outputs."""
    with torch.no_grad():
        m = mid.double().numpy()
        f = final.double().numpy()
        if config.arch == "paper":
            phys = target_norm.invert(np.column_stack([m, f]))
            return {
                "phase_pct": np.mod(phys[:, 0], 100.0),
                "speed_mps": phys[:, 1],
                "ankle_angle_deg": phys[:, 2],
                "ankle_velocity_dps": phys[:, 3],
            }
        assert isinstance(net, OursNet)
        chain_n = net.chain_velocity(mid, final).double().numpy()
        phys = target_norm.invert(np.column_stack([m, f]))
        sc, mu = target_norm.scale[5], target_norm.mean[5]
        direct, chain = phys[:, 5], chain_n * sc + mu
        vel = {"direct": direct, "chain": chain, "mean": 0.5 * (direct + chain)}
        phase = np.mod(np.degrees(np.arctan2(phys[:, 1], phys[:, 0])) / 3.6, 100.0)
        return {
            "phase_pct": phase,
            "speed_mps": phys[:, 2],
            "ankle_angle_deg": phys[:, 4],
            "ankle_velocity_dps": vel[config.velocity_mode],
        }

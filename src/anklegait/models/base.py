"""The estimator interface shared by the networks, the baselines and the oracle.

An estimator is configured by keyword arguments to ``__init__`` (stored, nothing else),
learns in ``fit(dataset)`` (results in attributes ending in ``_``, returns ``self``) and
predicts with ``predict(dataset)``: a DataFrame with the same row order as
``dataset.frame`` and a subset of the label columns; an output the estimator cannot give is
absent (listed in ``outputs_``), a sample it cannot estimate yet (start-up) is NaN.
Predictions are causal: a sample's estimate uses only that trial's samples up to it.

:class:`BaseEstimator` gives every estimator ``get_params`` / ``set_params`` / ``clone``
built from its ``__init__`` signature (the scikit-learn / tpcp convention). A parameter whose
value is a frozen dataclass (the network's :class:`~anklegait.models.networks.NetConfig`)
is *nested*: ``get_params()`` also lists its fields under their own names, and
``set_params(width=48)`` replaces the dataclass with one whose ``width`` is 48.
"""

from __future__ import annotations

import copy
import dataclasses
import inspect
from typing import Any, Protocol, Self, runtime_checkable

import pandas as pd

from anklegait.data.dataset import Dataset


@runtime_checkable
class GaitEstimator(Protocol):
    """Protocol of every gait estimator."""

    outputs_: tuple[str, ...]

    def fit(self, dataset: Dataset) -> Self:
        """Learn from a labelled dataset; return ``self``."""
        ...

    def predict(self, dataset: Dataset) -> pd.DataFrame:
        """Causal estimates for every row of ``dataset.frame`` (columns: ``outputs_``)."""
        ...


class OutOfRangeWarning(UserWarning):
    """Data outside what the model was trained on: its estimates there are extrapolations."""


def _is_nested(value: Any) -> bool:
    return dataclasses.is_dataclass(value) and not isinstance(value, type)


class BaseEstimator:
    """Parameters from the ``__init__`` signature: get, set, clone, repr.

    Subclasses take keyword-only parameters, store each under its own name in ``__init__``
    and do nothing else there (validation happens in ``fit``).
    """

    def fit(self, dataset: Dataset) -> Self:
        """Learn from a labelled dataset; return ``self`` (every subclass implements it)."""
        raise NotImplementedError(f"{type(self).__name__}.fit")

    def predict(self, dataset: Dataset) -> pd.DataFrame:
        """Causal estimates for every row of ``dataset.frame`` (columns: ``outputs_``)."""
        raise NotImplementedError(f"{type(self).__name__}.predict")

    @classmethod
    def param_names(cls) -> tuple[str, ...]:
        """The ``__init__`` parameters, in signature order."""
        if cls.__init__ is object.__init__:
            return ()
        sig = inspect.signature(cls.__init__)
        names = []
        for p in list(sig.parameters.values())[1:]:
            if p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
                raise TypeError(f"{cls.__name__}.__init__ must not take *args or **kwargs")
            names.append(p.name)
        return tuple(names)

    def get_params(self, deep: bool = True) -> dict[str, Any]:
        """The ``__init__`` parameters and their values; with ``deep`` also the fields of
        every dataclass-valued parameter, under the field names."""
        params = {name: getattr(self, name) for name in self.param_names()}
        if deep:
            for name, value in list(params.items()):
                if _is_nested(value):
                    for f in dataclasses.fields(value):
                        if f.name in params:
                            raise TypeError(
                                f"{type(self).__name__}: field {f.name!r} of {name} "
                                "shadows a parameter"
                            )
                        params[f.name] = getattr(value, f.name)
        return params

    def set_params(self, **params: Any) -> Self:
        """Set parameters (or fields of a dataclass-valued parameter); return ``self``.

        Unknown names raise ``ValueError`` naming them; a new nested value is validated by
        the dataclass itself (``NetConfig`` raises for a bad width)."""
        own = self.param_names()
        nested: dict[str, dict[str, Any]] = {}
        for key, value in params.items():
            if key in own:
                setattr(self, key, value)
                continue
            owner = self._nested_owner(key)
            if owner is None:
                raise ValueError(
                    f"{type(self).__name__}: unknown parameter {key!r}; "
                    f"valid: {', '.join(sorted(self.get_params()))}"
                )
            nested.setdefault(owner, {})[key] = value
        for owner, fields in nested.items():
            setattr(self, owner, dataclasses.replace(getattr(self, owner), **fields))
        return self

    def _nested_owner(self, field: str) -> str | None:
        for name in self.param_names():
            value = getattr(self, name)
            if _is_nested(value) and field in {f.name for f in dataclasses.fields(value)}:
                return name
        return None

    def clone(self) -> Self:
        """A new, unfitted estimator with equal parameters (estimator-valued parameters are
        cloned, others copied)."""
        params = {}
        for name, value in self.get_params(deep=False).items():
            params[name] = value.clone() if isinstance(value, BaseEstimator) else copy.copy(value)
        return type(self)(**params)

    def fitted_attributes(self) -> dict[str, Any]:
        """What ``fit`` learned: the instance attributes ending in ``_``."""
        return {k: v for k, v in vars(self).items() if k.endswith("_") and not k.startswith("_")}

    def __repr__(self) -> str:
        sig = inspect.signature(type(self).__init__)
        shown = []
        for name, value in self.get_params(deep=False).items():
            default = sig.parameters[name].default
            if default is inspect.Parameter.empty or value != default:
                shown.append(f"{name}={value!r}")
        return f"{type(self).__name__}({', '.join(shown)})"

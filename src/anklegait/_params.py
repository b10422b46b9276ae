"""Keyword parameters as an object's configuration: get, set, clone, repr.

The scikit-learn / tpcp convention shared by the estimators (:mod:`anklegait.models.base`)
and the controllers (:mod:`anklegait.control.controllers`): ``__init__`` takes keyword
parameters and stores each under its own name, nothing else; what ``fit`` learns sits in
attributes ending in ``_``. A parameter whose value is a frozen dataclass is *nested*:
``get_params()`` also lists its fields, ``set_params(field=...)`` replaces the dataclass.
"""

from __future__ import annotations

import copy
import dataclasses
import inspect
from typing import Any, Self

from anklegait.errors import ParameterError


def _is_nested(value: Any) -> bool:
    return dataclasses.is_dataclass(value) and not isinstance(value, type)


class Parameterised:
    """Parameters from the ``__init__`` signature: get, set, clone, repr."""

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
                raise ParameterError(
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
            params[name] = value.clone() if isinstance(value, Parameterised) else copy.copy(value)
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

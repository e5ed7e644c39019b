"""Scenes in physical units: what one simulation simulates.

A :class:`Scene` is plain data (nested dataclasses, SI units, distance from the planet in km).
Every effect is switched on or off in the scene; the core compiles a simulation that contains
only the effects that are on. Validation happens in the core before any work: a bad value raises
``ValueError`` naming the parameter, the value and what is allowed.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import math
import numbers
import types
import typing
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ringsim import _core
from ringsim.scene_fields import Friction, Gravity, Impacts, SceneFields, Sizes

__all__ = ["Friction", "Gravity", "Impacts", "Scene", "Sizes"]  # the groups' records come from the table


@dataclass
class Scene(SceneFields):
    """One local shearing-box simulation. Defaults are the paper's standard case; every field is documented in
    docs/parameters.md (generated, as the fields are, from the core's parameter table)."""

    @classmethod
    def standard(cls, **overrides: Any) -> Scene:
        """The paper's standard case (N = 500, r = 1 m, τ = 0.25, Bridges ε_n, k_f = 0, ΔT = 0.001,
        ω0/Ω = 400, linear gravity expansion, R_grav = 30 m; fast stepping), with top-level overrides."""
        return cls(**overrides)

    def to_core(self) -> _core.SceneConfig:
        """The core's record of this scene; wrong types raise ValueError naming the parameter."""
        config = _core.SceneConfig()
        _fill(config, self, "")
        return config

    def validate(self) -> None:
        """Raises ValueError naming the first bad parameter (the core's checks, before any work)."""
        _core.derive(self.to_core())

    @property
    def derived(self) -> dict[str, float]:
        """Ω (s^-1), period (s), L (m), Sigma (kg m^-2), r_p, r_p_extreme, lambda_cr (m), L_over_lambda_cr,
        v_esc (m s^-1), D_clump (m), omega0 (s^-1), impact_duration (s), dt (s), steps_per_gravity,
        steps_per_orbit, c_init (m s^-1). Validates the scene."""
        return dict(_core.derive(self.to_core()))

    def as_dict(self) -> dict[str, Any]:
        """Nested plain data (what a YAML scene file holds); numpy scalars as the Python numbers they are."""
        return dataclasses.asdict(self, dict_factory=_plain_dict)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Scene:
        """A scene from nested plain data, defaults for what is missing; unknown keys raise ValueError."""
        return _build(cls, data, "")

    def with_values(self, values: Mapping[str, Any]) -> Scene:
        """A copy with parameters set by dotted keys (``{"a_km": 140000, "friction.k_f": 0.1}``); unknown keys and
        groups given a plain value raise ValueError."""
        data = self.as_dict()
        for key, value in values.items():
            *path, leaf = key.split(".")
            target = data
            for part in path:
                if not isinstance(target.get(part), dict):
                    raise ValueError(f"unknown scene parameter '{key}'")
                target = target[part]
            if leaf not in target:
                raise ValueError(f"unknown scene parameter '{key}'")
            if isinstance(target[leaf], dict):
                raise ValueError(f"scene parameter '{key}' is a group: set one of its fields, e.g. '{key}.<field>'")
            target[leaf] = value
        return Scene.from_dict(data)


def _plain_dict(items: list[tuple[str, Any]]) -> dict[str, Any]:
    return {key: value.item() if isinstance(value, np.generic) else value for key, value in items}


@functools.cache
def _type_hints(kind: type) -> dict[str, Any]:
    return typing.get_type_hints(kind)  # resolving the annotations costs ~0.4 ms: planning a survey builds 10⁴ scenes


# Switches that were booleans before they became laws, so that an old scene file is told what to write instead.
_RENAMED = {
    "friction.enabled": "friction.law: 'coulomb' or 'none'",
    "gravity.enabled": "gravity.law: 'direct' or 'none'",
}


def _build(kind: type, data: Mapping[str, Any], prefix: str) -> Any:
    if not isinstance(data, Mapping):
        raise ValueError(f"scene group '{prefix.rstrip('.') or 'scene'}' must be a mapping, got {data!r}")
    names = {f.name: f for f in dataclasses.fields(kind)}
    unknown = sorted(set(data) - set(names))
    if unknown:
        allowed = ", ".join(names)
        renamed = _RENAMED.get(prefix + unknown[0])
        hint = f" ({prefix}{unknown[0]} is now {renamed})" if renamed else ""
        raise ValueError(f"unknown scene parameter '{prefix}{unknown[0]}': allowed here are {allowed}{hint}")
    hints = _type_hints(kind)
    values = {}
    for name, value in data.items():
        sub = hints[name]
        nested = dataclasses.is_dataclass(sub)
        values[name] = _build(typing.cast(type, sub), value, f"{prefix}{name}.") if nested else value
    return kind(**values)


INT64_MAX = 2**63 - 1  # the core's integers (n_particles, seed) are 64-bit
_TYPE_NAMES = {bool: "true or false", int: "an integer", float: "a number", str: "a string"}


def _accepts(kind: Any, value: Any) -> bool:
    """Python and numpy scalars alike (numpy.int64 is an integer, numpy.float32 a number); bool is not a number."""
    if typing.get_origin(kind) in (typing.Union, types.UnionType):
        return any(_accepts(k, value) for k in typing.get_args(kind))
    if kind is type(None):
        return value is None
    if kind is bool:
        return isinstance(value, bool | np.bool_)
    if isinstance(value, bool | np.bool_):
        return False
    if kind is int:
        return isinstance(value, numbers.Integral)
    if kind is float:
        return isinstance(value, numbers.Real)
    return isinstance(value, kind)


def _type_name(kind: Any) -> str:
    if typing.get_origin(kind) in (typing.Union, types.UnionType):
        return " or ".join("none (null)" if k is type(None) else _type_name(k) for k in typing.get_args(kind))
    return _TYPE_NAMES.get(kind, str(kind))


def _core_value(name: str, kind: Any, value: Any) -> Any:
    """`value` in the form the core's field takes, or ValueError naming the parameter, the value and what is allowed."""
    if not _accepts(kind, value):
        raise ValueError(f"scene parameter '{name}' = {value!r} is not allowed: must be {_type_name(kind)}")
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, numbers.Integral) and kind is int:
        if not -INT64_MAX - 1 <= int(value) <= INT64_MAX:
            raise ValueError(f"scene parameter '{name}' = {value} is not allowed: must be an integer below 2^63")
        return int(value)
    if isinstance(value, numbers.Real):
        return float(value)
    return value


def _fill(target: Any, source: Any, prefix: str) -> None:
    hints = _type_hints(type(source))  # type: ignore[arg-type]  # a class is hashable; mypy's type[Any] is not
    for f in dataclasses.fields(source):
        name, value = prefix + f.name, getattr(source, f.name)
        if dataclasses.is_dataclass(value):
            _fill(getattr(target, f.name), value, name + ".")
            continue
        setattr(target, f.name, _core_value(name, hints[f.name], value))


NON_FINITE = {"nan": math.nan, "inf": math.inf, "+inf": math.inf, "-inf": -math.inf}


def parse_value(text: str) -> Any:
    """A --set value: JSON where it parses (numbers, true/false, null), nan and inf as the numbers they are (so the
    range check, not the type check, refuses them), else the plain string."""
    if text.strip().lower() in NON_FINITE:
        return NON_FINITE[text.strip().lower()]
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def overrides(assignments: Sequence[str]) -> dict[str, Any]:
    """``key=value`` strings (dotted keys for groups: ``friction.k_f=0.1``) as a mapping for Scene.with_values."""
    values: dict[str, Any] = {}
    for assignment in assignments:
        key, sep, text = assignment.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"--set {assignment!r} is not allowed: must be key=value, e.g. a_km=140000")
        values[key.strip()] = parse_value(text)
    return values

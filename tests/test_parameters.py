"""The parameter table (core/parameters.hpp): the files made from it are current, and every rule it states — allowed
values, the switch that makes a parameter live — is what validation enforces, checked row by row from the table
itself so that a new parameter is covered the day it is added."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest

from ringsim import Scene, _core, parameters
from ringsim.survey import plan as survey

REPO = Path(__file__).resolve().parents[1]


def test_generated_files_are_current():
    """scene_fields.py, docs/parameters.md and the stub's parameter records are what the table makes now: edit the
    table, then run `python -m ringsim.parameters --write`."""
    assert parameters.stale(REPO) == []
    assert parameters.main(["--check", "--repo", str(REPO)]) == 0


def test_the_table_covers_every_field_of_the_core_records():
    in_table = set(parameters.names())
    config = _core.SceneConfig()
    groups = [g[0] for g in _core.parameter_groups()]
    fields = {name for name in dir(config) if not name.startswith("_") and name not in groups}
    for group in groups:
        fields |= {f"{group}.{name}" for name in dir(getattr(config, group)) if not name.startswith("_")}
    assert fields == in_table
    for row in parameters.table():
        assert row["doc"] and row["unit"] is not None, row["name"]
        live = row["live_when"]
        if live is not None:
            switch = parameters.by_name(live[0])
            assert switch["kind"] == "choice" and live[1] in switch["choices"], row["name"]
            assert switch["live_when"] is None, f"{row['name']}: a switch that is itself switched"


def test_python_defaults_are_the_tables():
    data = Scene().as_dict()
    for row in parameters.table():
        value: Any = data
        for part in row["name"].split("."):
            value = value[part]
        assert value == row["default"], row["name"]


def _with(name: str, value: Any, **switches: Any) -> Scene:
    return Scene().with_values({**switches, name: value})


def _other_value(row: dict[str, Any]) -> Any:
    """A value of the parameter that is allowed and not its default."""
    if row["kind"] == "choice":
        return next(c for c in row["choices"] if c != row["default"])
    if row["kind"] == "integer":
        return int(row["default"]) + 1
    lo, hi = row["minimum"], row["maximum"]
    default = row["default"] if row["default"] is not None else lo
    return default + 0.25 * (hi - default) if hi - default > 0 else 0.5 * (lo + hi)


LIVE_SWITCHED = [row for row in parameters.table() if row["live_when"] is not None]


@pytest.mark.parametrize("row", LIVE_SWITCHED, ids=[r["name"] for r in LIVE_SWITCHED])
def test_a_parameter_its_switch_makes_inert_is_refused_naming_both(row):
    switch, live_value = row["live_when"]
    others = [c for c in parameters.by_name(switch)["choices"] if c != live_value]
    assert others, f"{switch} has no value under which {row['name']} is inert"
    value = _other_value(row)
    for other in others:
        with pytest.raises(ValueError) as refused:
            _with(row["name"], value, **{switch: other}).validate()
        message = str(refused.value)
        assert f"'{row['name']}'" in message and f"{switch} = '{other}'" in message and live_value in message
    _with(row["name"], row["default"], **{switch: others[0]}).validate()  # its default is no setting at all


def _outside(row: dict[str, Any]) -> list[float]:
    """Values just outside the allowed interval, on each side (the bound itself where it is excluded)."""
    lo, hi = row["minimum"], row["maximum"]
    step = 1e-6 * max(abs(lo), abs(hi), 1.0)
    values = [lo - step if row["minimum_closed"] else lo, hi + step if row["maximum_closed"] else hi]
    return [*values, math.nan] if row["kind"] != "integer" else [math.floor(lo) - 1]


NUMBERS = [row for row in parameters.table() if row["kind"] in ("real", "optional real", "integer")]


@pytest.mark.parametrize("row", NUMBERS, ids=[r["name"] for r in NUMBERS])
def test_values_outside_the_tables_bounds_are_refused_naming_the_parameter(row):
    live = {row["live_when"][0]: row["live_when"][1]} if row["live_when"] else {}
    for value in _outside(row):
        if row["kind"] == "integer" and value < -(2**63):
            continue
        with pytest.raises(ValueError, match=f"'{row['name']}'"):
            _with(row["name"], int(value) if row["kind"] == "integer" else value, **live).validate()


CHOICES = [row for row in parameters.table() if row["kind"] == "choice"]


@pytest.mark.parametrize("row", CHOICES, ids=[r["name"] for r in CHOICES])
def test_a_choice_outside_the_table_is_refused_listing_the_allowed(row):
    with pytest.raises(ValueError) as refused:
        _with(row["name"], "no_such_value").validate()
    message = str(refused.value)
    assert f"'{row['name']}' = 'no_such_value'" in message
    assert all(f"'{c}'" in message for c in row["choices"])


def test_an_old_boolean_switch_is_told_its_law():
    with pytest.raises(ValueError, match=r"friction\.enabled is now friction\.law: 'coulomb' or 'none'"):
        Scene.from_dict({"friction": {"enabled": True}})


def test_the_survey_schema_takes_its_scene_keys_from_the_table():
    """A configuration's scene keys are the table's: an unknown one is refused when validated, before planning."""
    config = {"scene": {"friction.enabled": True}}
    schema = REPO / "config" / "schema.yaml"
    with pytest.raises(survey.ConfigError, match=r"'friction.enabled' is not a scene parameter"):
        survey.validate_config(config, schema)

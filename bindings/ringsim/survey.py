"""A survey configuration (config/config.yaml, config/paper.yaml) turned into runs.

The workflow (workflow/Snakefile) and its scripts share this module: it validates a configuration against
config/schema.yaml with messages that name the key, builds every run's scene and checks it (eq. 11 and the rest
of the core's rules) before any job is planned, and names every run by a readable, typed path::

    results/runs/<experiment>/<dim>~<value>/a_km~<km>/seed~<NN>.nc      (results/runs/standard/a_km~.../seed~..)

Runs whose scene and settings are identical (the standard value inside the omega0, friction, ... experiments)
are simulated once: every (experiment, value, a_km, seed) point maps to the run of the first experiment that
needs it, in the order of the configuration with `standard` first.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .diagnostics import default_renyi_grid
from .run import RunSettings
from .scene import Scene

RUNS_DIR = "results/runs"
DEFAULT_Q_H = 5.0  # the paper's q_H for N = 500, tau = 0.25
DEFAULT_TIMESERIES = (
    "H_q",
    "c_total",
    "c_local",
    "toomre_q",
    "impact_rate",
    "aggregate_n_members",
    "aggregate_mass_fraction",
    "aggregate_spin_z_over_omega",
    "aggregate_b_over_a",
    "aggregate_c_over_a",
)


class ConfigError(ValueError):
    """A survey configuration that cannot run; the message names the key, the value and what is allowed."""


# --------------------------------------------------------------------------------------------------------------------
# Validation against the schema


def _key(path: Any) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "(top level)"


def validate_config(config: Mapping[str, Any], schema_path: str | Path) -> dict[str, Any]:
    """Checks `config` against the JSON schema (YAML file) and returns a copy with the schema's defaults filled in.
    Raises ConfigError naming every bad key with its value and the rule it breaks."""
    import jsonschema
    import yaml

    schema = yaml.safe_load(Path(schema_path).read_text(encoding="utf-8"))
    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(config), key=lambda e: list(e.absolute_path))
    if errors:
        lines = []
        for err in errors:
            # oneOf failures: the deepest sub-error is the one that says what is wrong (a_km: [10] is below the
            # minimum, not "not an object"); it also names the key most precisely
            leaf = err
            while leaf.context:
                leaf = max(leaf.context, key=lambda e: (len(e.absolute_path), -len(e.message)))
            where = _key(leaf.absolute_path)
            description = leaf.schema.get("description", "") if isinstance(leaf.schema, dict) else ""
            if not description and isinstance(err.schema, dict):
                description = err.schema.get("description", "")
            line = f"config key '{where}' = {json.dumps(leaf.instance, default=str)[:120]}: {leaf.message}"
            if description:
                line += f" (allowed: {description.strip()})"
            lines.append(line)
        raise ConfigError("invalid survey configuration:\n  " + "\n  ".join(lines))
    return _with_defaults(dict(config), schema, schema)


def _with_defaults(data: dict[str, Any], schema: Mapping[str, Any], root: Mapping[str, Any]) -> dict[str, Any]:
    def resolve(node: Mapping[str, Any]) -> Mapping[str, Any]:
        ref = node.get("$ref")
        if ref:
            target: Any = root
            for part in ref.lstrip("#/").split("/"):
                target = target[part]
            return {**target, **{k: v for k, v in node.items() if k != "$ref"}}
        return node

    props = resolve(schema).get("properties", {})
    for name, sub in props.items():
        if name == "experiments":  # an experiment's settings are layers over the top level's: absent means inherit
            continue
        sub = resolve(sub)
        if name not in data and "default" in sub and sub.get("type") == "object":
            data[name] = {}
        if name in data and isinstance(data[name], dict) and sub.get("type") == "object":
            data[name] = _with_defaults(dict(data[name]), sub, root)
        elif name not in data and "default" in sub and sub.get("type") != "object":
            data[name] = sub["default"]
    return data


# --------------------------------------------------------------------------------------------------------------------
# Grids


def distances(spec: Any, where: str = "a_km") -> list[int]:
    """A list of distances (km) or a {start, stop, step} range with both ends included; `where` names the key."""
    if isinstance(spec, Mapping):
        start, stop, step = int(spec["start"]), int(spec["stop"]), int(spec["step"])
        if stop < start:
            raise ConfigError(f"config key '{where}' = {dict(spec)}: stop must be >= start")
        return list(range(start, stop + 1, step))
    return [int(a) for a in spec]


def label_of(value: Any) -> str:
    """The path label of a plain value exactly as the configuration writes it (400 -> '400', 0.001 -> '0.001')."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float) and math.isfinite(value):
        return repr(value)
    return str(value)


@dataclass(frozen=True)
class Value:
    """One value of an experiment: its label and how it changes the experiment's scene and settings."""

    label: str
    overrides: dict[str, Any]
    run: dict[str, Any]
    a_km: tuple[int, ...]
    q_H: float


# The planner's paper-mode cost model, single core: seconds per RK4 step, per particle-step (impacts) and per gravity
# pair and refresh. Calibrated on the 79 runs of the quick survey (2026-12-16, a 2 GHz Xeon core), whose measured
# times are 0.3-2.9 times the model's (median 1.0; the slowest are runs where everything clumps).
SECONDS_PER_STEP = 1.65e-4
SECONDS_PER_PARTICLE_STEP = 1.65e-7
SECONDS_PER_GRAVITY_PAIR = 5.6e-8


def model_seconds(scene: Scene, orbits: float) -> float:
    """Single-core seconds of `orbits` orbital periods of `scene` in paper mode by the planner's cost model: steps
    times (SECONDS_PER_STEP + N SECONDS_PER_PARTICLE_STEP) plus gravity refreshes times N(N-1)/2 pairs times
    SECONDS_PER_GRAVITY_PAIR. Its relative costs (N, ω0/Ω, ΔT, orbits) are what a survey estimate rests on; its
    absolute scale is one machine's, which :func:`ringsim.bench.survey_core_hours` replaces by a measured one."""
    derived = scene.derived
    n = scene.n_particles
    steps = derived["steps_per_orbit"] * orbits
    refreshes = steps / derived["steps_per_gravity"] if scene.gravity.enabled else 0.0
    return float(
        steps * (SECONDS_PER_STEP + n * SECONDS_PER_PARTICLE_STEP)
        + refreshes * n * (n - 1) / 2 * SECONDS_PER_GRAVITY_PAIR
    )


@dataclass(frozen=True)
class Run:
    """One simulation: a scene, its run settings and where its file goes."""

    run_id: str  # e.g. "friction/k_f~0.1/a_km~140000/seed~03"
    scene: Scene
    settings: RunSettings

    @property
    def path(self) -> str:
        return f"{RUNS_DIR}/{self.run_id}.nc"

    def estimate(self) -> dict[str, float]:
        """Rough single-core cost of a run: runtime (minutes) and memory (MB) requests for a scheduler.
        "seconds" is :func:`model_seconds` of the run (paper mode); measured times are 0.3-2.9 times it on the
        calibration machine, so the request is 4 times the estimate plus 10 minutes."""
        n = self.scene.n_particles
        orbits = self.settings.orbits
        seconds = model_seconds(self.scene, orbits)
        samples = orbits / self.settings.sample_every
        records_mb = samples * n * 4 / 1e6 + orbits / self.settings.snapshot_every * n * 80 / 1e6
        return {
            "seconds": seconds,
            "runtime_min": math.ceil(10 + 4 * seconds / 60),
            "mem_mb": math.ceil(400 + 3 * records_mb + n * 0.05),
        }


@dataclass(frozen=True)
class Experiment:
    name: str
    dim: str | None
    description: str
    values: tuple[Value, ...]
    seeds: int
    timeseries: tuple[str, ...]

    def points(self) -> Iterator[tuple[Value, int, int]]:
        for value in self.values:
            for a_km in value.a_km:
                for seed in range(1, self.seeds + 1):
                    yield value, a_km, seed

    def point_id(self, value: Value, a_km: int, seed: int) -> str:
        middle = f"/{self.dim}~{value.label}" if self.dim else ""
        return f"{self.name}{middle}/a_km~{a_km}/seed~{seed:02d}"


@dataclass
class Survey:
    """A validated configuration: its experiments, every distinct run, and which run serves each point."""

    config: dict[str, Any]
    experiments: dict[str, Experiment]
    runs: dict[str, Run] = field(default_factory=dict)  # run_id -> Run (distinct scenes only)
    sources: dict[str, str] = field(default_factory=dict)  # point id -> run_id that holds its data

    @property
    def label(self) -> str:
        return str(self.config["label"])

    def source(self, experiment: str, value: Value, a_km: int, seed: int) -> Run:
        return self.runs[self.sources[self.experiments[experiment].point_id(value, a_km, seed)]]

    def model_seconds(self) -> float:
        """Single-core seconds of every distinct run by the planner's cost model (:func:`model_seconds`)."""
        return sum(model_seconds(run.scene, run.settings.orbits) for run in self.runs.values())

    def run_files(self, experiment: str) -> list[str]:
        """Every run file an experiment reads, in the order of its points."""
        exp = self.experiments[experiment]
        return [self.source(experiment, v, a, s).path for v, a, s in exp.points()]


def _settings(base: Mapping[str, Any], *layers: Mapping[str, Any], where: str, n: int, q_h: float) -> RunSettings:
    merged = {**base}
    for layer in layers:
        merged.update(layer)
    try:
        settings = RunSettings(**merged)
        # every run also keeps H_q at its own ~5-particles-per-cell grid and its value's q_H (method 3)
        settings = dataclasses.replace(
            settings,
            renyi_grids=tuple(sorted({*settings.renyi_grids, default_renyi_grid(n)})),
            renyi_q=tuple(sorted({*settings.renyi_q, q_h})),
        )
        settings.validate()
    except (TypeError, ValueError) as err:
        raise ConfigError(f"config key '{where}.run': {err}") from err
    return settings


def _values(name: str, spec: Mapping[str, Any], top_a: tuple[int, ...]) -> tuple[Value, ...]:
    exp_a = tuple(distances(spec["a_km"], f"experiments.{name}.a_km")) if "a_km" in spec else top_a
    q_h = float(spec.get("q_H", DEFAULT_Q_H))
    if "values" not in spec:
        return (Value("all", {}, {}, exp_a, q_h),)
    out = []
    for k, item in enumerate(spec["values"]):
        where = f"experiments.{name}.values[{k}]"
        if isinstance(item, Mapping):
            out.append(
                Value(
                    str(item["label"]),
                    dict(item.get("set", {})),
                    dict(item.get("run", {})),
                    tuple(distances(item["a_km"], f"{where}.a_km")) if "a_km" in item else exp_a,
                    float(item.get("q_H", q_h)),
                )
            )
        else:
            if "parameter" not in spec:
                raise ConfigError(
                    f"config key '{where}' = {item!r}: a plain value needs 'experiments.{name}.parameter' "
                    "(the scene key it sets), or write the value as {label, set}"
                )
            out.append(Value(label_of(item), {spec["parameter"]: item}, {}, exp_a, q_h))
    labels = [v.label for v in out]
    if len(set(labels)) != len(labels):
        raise ConfigError(f"config key 'experiments.{name}.values': labels {labels} repeat: each value needs its own")
    if len(out) > 1 and "dim" not in spec:
        raise ConfigError(f"config key 'experiments.{name}.dim' is missing: an experiment with values needs a dim name")
    return tuple(out)


def _canonical(data: Any) -> Any:
    """Numbers as floats (400 and 400.0 are the same scene), booleans and words as they are."""
    if isinstance(data, bool) or data is None or isinstance(data, str):
        return data
    if isinstance(data, (int, float)):
        return float(data)
    if isinstance(data, Mapping):
        return {key: _canonical(value) for key, value in data.items()}
    if isinstance(data, (list, tuple)):
        return [_canonical(value) for value in data]
    return str(data)


def _identity(scene: Scene, settings: RunSettings) -> str:
    """What makes two runs the same simulation: the scene and the run settings, less the Renyi grids and exponents
    that only choose which H_q the file keeps (a shared run keeps them all, see _with_renyi)."""
    kept = {k: v for k, v in dataclasses.asdict(settings).items() if k not in ("renyi_grids", "renyi_q")}
    return json.dumps(_canonical([dataclasses.asdict(scene), kept]), sort_keys=True)


def _with_renyi(settings: RunSettings, other: RunSettings) -> RunSettings:
    return dataclasses.replace(
        settings,
        renyi_grids=tuple(sorted({*settings.renyi_grids, *other.renyi_grids})),
        renyi_q=tuple(sorted({*settings.renyi_q, *other.renyi_q})),
    )


def plan(config: Mapping[str, Any]) -> Survey:
    """Builds every run of a (schema-validated) configuration and checks its scene; raises ConfigError naming
    the key of the first bad value, before any job is planned."""
    cfg = dict(config)
    base = Scene.standard()
    try:
        standard = base.with_values(cfg["scene"])
    except ValueError as err:
        raise ConfigError(f"config key 'scene': {err}") from err
    top_a = tuple(distances(cfg["a_km"]))
    experiments: dict[str, Experiment] = {}
    survey = Survey(cfg, experiments)
    by_identity: dict[tuple[str, int, int], str] = {}
    order = ["standard"] + [name for name in cfg["experiments"] if name != "standard"]
    for name in order:
        spec = cfg["experiments"][name] or {}
        values = _values(name, spec, top_a)
        exp = Experiment(
            name,
            spec.get("dim") if "values" in spec else None,
            str(spec.get("description", "")).strip(),
            values,
            int(spec.get("seeds", cfg["seeds"])),
            tuple(spec.get("timeseries", DEFAULT_TIMESERIES)),
        )
        experiments[name] = exp
        try:
            exp_scene = standard.with_values(spec.get("set", {}))
        except ValueError as err:
            raise ConfigError(f"config key 'experiments.{name}.set': {err}") from err
        for index, value in enumerate(values):
            where = f"experiments.{name}" + (f".values[{index}]" if "values" in spec else "")
            try:
                scene = exp_scene.with_values(value.overrides)
            except ValueError as err:
                raise ConfigError(f"config key '{where}.set': {err}") from err
            settings = _settings(
                cfg["run"], spec.get("run", {}), value.run, where=where, n=scene.n_particles, q_h=value.q_H
            )
            # The identity of a run is its value's scene and settings plus (a_km, seed); validity does not depend
            # on the distance, and depends on the seed only through drawn radii (L, D_clump of a size distribution).
            value_identity = _identity(scene, settings)
            seed_matters = scene.sizes.law != "identical"
            for a_km, seed in ((a, s) for a in value.a_km for s in range(1, exp.seeds + 1)):
                run_scene = dataclasses.replace(scene, a_km=float(a_km), seed=seed)
                run = Run(exp.point_id(value, a_km, seed), run_scene, settings)
                identity = (value_identity, a_km, seed)
                if identity not in by_identity:
                    if seed_matters or seed == 1 or (value_identity, a_km, 1) not in by_identity:
                        try:
                            run_scene.validate()
                        except ValueError as err:
                            raise ConfigError(f"config key '{where}' at a_km = {a_km}, seed {seed}: {err}") from err
                    by_identity[identity] = run.run_id
                    survey.runs[run.run_id] = run
                else:  # a shared run keeps the Renyi grids and exponents that each of its points asks for
                    shared = survey.runs[by_identity[identity]]
                    survey.runs[shared.run_id] = dataclasses.replace(
                        shared, settings=_with_renyi(shared.settings, settings)
                    )
                survey.sources[run.run_id] = by_identity[identity]
    return survey


def load(config_path: str | Path, schema_path: str | Path) -> Survey:
    """Reads, validates and plans a configuration file (what the workflow's scripts do when run on their own)."""
    import yaml

    path = Path(config_path)
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as err:
        raise ConfigError(f"cannot read the survey configuration {path}: {err}") from err
    if not isinstance(data, dict):
        raise ConfigError(f"the survey configuration {path} must be a mapping of keys")
    return plan(validate_config(data, schema_path))


def survey_info(survey: Survey) -> dict[str, Any]:
    """What every output of the workflow is labelled with."""
    cfg = survey.config
    return {
        "label": survey.label,
        "survey": cfg["survey"],
        "reduced": cfg["reduced"],
        "bootstrap": cfg["bootstrap"],
        "steady_state": cfg["steady_state"],
        "snapshot_figures": cfg["snapshot_figures"],
    }


def experiment_json(survey: Survey, name: str) -> str:
    """An experiment's values and the point each of its run files holds, in the order of :meth:`run_files`."""
    exp = survey.experiments[name]
    return json.dumps(
        {
            "name": exp.name,
            "dim": exp.dim,
            "description": exp.description,
            "timeseries": list(exp.timeseries),
            "values": [{"label": v.label, "set": v.overrides, "q_H": v.q_H, "a_km": list(v.a_km)} for v in exp.values],
            "points": [[v.label, a, s] for v, a, s in exp.points()],
        },
        sort_keys=True,
    )

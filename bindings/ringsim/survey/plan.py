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

from ringsim import parameters
from ringsim.diagnostics.measures import default_renyi_grid
from ringsim.run.runner import RunSettings
from ringsim.scene import Scene
from ringsim.survey.cost import model_seconds
from ringsim.survey.refine import Refinement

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
# What each output of the report rests on: read by the Snakemake rules, the table, figure and report scripts

TABLES = ("table1", "table2", "table3", "table4")
FIGURES = tuple(f"fig{k:02d}" for k in range(1, 14))
# The experiments each table and figure rests on (its inputs, and the runs and CPU-hours it reports).
TABLE_EXPERIMENTS: dict[str, tuple[str, ...]] = {
    "table1": ("omega0", "gravity_dt", "particles"),
    "table2": ("restitution", "friction", "sizes", "optical_depth"),
    "table3": ("restitution", "friction", "optical_depth"),
    "table4": ("sizes",),
}
FIGURE_EXPERIMENTS: dict[str, tuple[str, ...]] = {
    "fig01": ("snapshots",),
    "fig02": ("snapshots",),
    "fig03": ("standard",),
    "fig04": ("standard",),
    "fig05": ("snapshots",),
    "fig06": ("density",),
    "fig07": ("omega0", "gravity_dt", "particles"),
    "fig08": ("restitution", "friction"),
    "fig09": ("sizes",),
    "fig10": ("optical_depth",),
    "fig11": ("optical_depth",),
    "fig12": ("aggregates",),
    "fig13": ("gravity_method",),
}
# Figures drawn from particle snapshots read the experiment's run files themselves.
FIGURE_RUNS = {"fig01": "snapshots", "fig02": "snapshots", "fig05": "snapshots", "fig12": "aggregates"}
# The report's movie shows a run of this experiment (workflow/scripts/movie.py chooses which).
MOVIE_EXPERIMENT = "aggregates"
# Table 4 is the steady state of the size distribution: the sizes experiment's value of this label, a power law.
SIZE_DISTRIBUTION_VALUE = "power_law"


def _check_table_needs(survey: Survey) -> None:
    """What a table reads that the schema cannot express, refused at planning rather than after every run."""
    if survey.config["survey"] == "table2":
        return  # Table 2 only: no Table 4
    sizes = survey.experiments["sizes"]
    labels = [v.label for v in sizes.values]
    if SIZE_DISTRIBUTION_VALUE not in labels:
        raise ConfigError(
            f"config key 'experiments.sizes.values': Table 4 reads the value labelled '{SIZE_DISTRIBUTION_VALUE}' "
            f"(a power-law size distribution); the labels here are {labels}"
        )
    value = sizes.value(SIZE_DISTRIBUTION_VALUE)
    law = survey.point_run("sizes", value.label, value.a_km[0], 1).scene.sizes.law
    if law != "power_law":
        raise ConfigError(
            f"config key 'experiments.sizes.values': the value '{SIZE_DISTRIBUTION_VALUE}' that Table 4 reads has "
            f"sizes.law = {law!r}; it must set sizes.law: power_law"
        )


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

    schema = _with_scene_keys(yaml.safe_load(Path(schema_path).read_text(encoding="utf-8")))
    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(config), key=lambda e: list(e.absolute_path))
    if errors:
        lines = []
        for err in errors:
            # oneOf failures: the branch the value comes closest to says what is wrong (a_km: [10] is below the
            # minimum, not "not an object"; {coarse} lacks a resolution, not a range's start), and its deepest
            # error names the key most precisely
            leaf = err
            while leaf.context:
                leaf = _closest_branch(leaf.context)
            where = _key(leaf.absolute_path)
            description = leaf.schema.get("description", "") if isinstance(leaf.schema, dict) else ""
            if not description and isinstance(err.schema, dict):
                description = err.schema.get("description", "")
            message = leaf.message
            if leaf.validator == "enum" and leaf.validator_value == list(parameters.names()):
                message = f"{leaf.instance!r} is not a scene parameter (docs/parameters.md lists them)"
            line = f"config key '{where}' = {json.dumps(leaf.instance, default=str)[:120]}: {message}"
            if description:
                line += f" (allowed: {description.strip()})"
            lines.append(line)
        raise ConfigError("invalid survey configuration:\n  " + "\n  ".join(lines))
    return _with_defaults(dict(config), schema, schema)


def _with_scene_keys(schema: dict[str, Any]) -> dict[str, Any]:
    """The schema with its scene keys (dotted overrides, an experiment's parameter) limited to the core's
    parameter table, which the schema file does not repeat."""
    defs = schema.get("$defs", {})
    scene_keys = {"enum": list(parameters.names())}
    if "dotted_overrides" in defs:
        defs["dotted_overrides"]["propertyNames"] = scene_keys
    experiment = defs.get("experiment", {}).get("properties", {})
    if "parameter" in experiment:
        experiment["parameter"] = {**experiment["parameter"], **scene_keys}
    return schema


def _closest_branch(errors: Any) -> Any:
    """Of a oneOf's sub-errors, the deepest of the branch with no type mismatch at its root and the fewest
    errors."""
    branches: dict[Any, list[Any]] = {}
    for e in errors:
        branches.setdefault(e.relative_schema_path[0] if e.relative_schema_path else None, []).append(e)

    def misfit(group: list[Any]) -> tuple[bool, int]:
        wrong_type = any(e.validator == "type" and not e.relative_path for e in group)
        return wrong_type, len(group)

    best = min(branches.values(), key=misfit)
    return max(best, key=lambda e: (len(e.absolute_path), -len(e.message)))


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


def grid(spec: Any, where: str = "a_km") -> tuple[tuple[int, ...], Refinement | None]:
    """A distances key: (the distances run first, the refinement or None). A fixed grid (a list or a range) is
    run as it is; {coarse, resolution} runs its coarse grid, then refines it (ringsim.survey.refine)."""
    if isinstance(spec, Mapping) and "coarse" in spec:
        coarse = tuple(distances(spec["coarse"], f"{where}.coarse"))
        try:
            return coarse, Refinement(tuple(sorted(coarse)), int(spec["resolution"]))
        except ValueError as err:
            raise ConfigError(f"config key '{where}': {err}") from err
    return tuple(distances(spec, where)), None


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
    a_km: tuple[int, ...]  # the distances planned before any run (a refined value's coarse grid)
    q_H: float
    refine: Refinement | None = None  # distances added where the accretion outcome changes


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
        """The points of the values on a fixed grid (a refined value's come from its refinement's plans)."""
        for value in self.values:
            if value.refine is None:
                for a_km in value.a_km:
                    for seed in range(1, self.seeds + 1):
                        yield value, a_km, seed

    def refined(self) -> list[Value]:
        return [v for v in self.values if v.refine is not None]

    def value(self, label: str) -> Value:
        for v in self.values:
            if v.label == label:
                return v
        raise KeyError(f"experiment {self.name} has no value {label!r}")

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
    # A refined value's runs at distances its plans add: the first point id prefix with its scene and settings
    # ("standard", "friction/k_f~0.1") -> that scene (seed 1, its first distance) and settings
    templates: dict[str, Run] = field(default_factory=dict)
    template_of: dict[tuple[str, str], str] = field(default_factory=dict)  # (experiment, label) -> prefix

    @property
    def label(self) -> str:
        return str(self.config["label"])

    def source(self, experiment: str, value: Value, a_km: int, seed: int) -> Run:
        return self.runs[self.sources[self.experiments[experiment].point_id(value, a_km, seed)]]

    def model_seconds(self) -> float:
        """Single-core seconds of every distinct run by the planner's cost model (:func:`model_seconds`)."""
        return sum(model_seconds(run.scene, run.settings.orbits) for run in self.runs.values())

    def run_files(self, experiment: str) -> list[str]:
        """The run files of an experiment's fixed-grid points, in their order."""
        exp = self.experiments[experiment]
        return [self.source(experiment, v, a, s).path for v, a, s in exp.points()]

    def point_run(self, experiment: str, label: str, a_km: int, seed: int) -> Run:
        """The run of any point of a refined value: the planned one where the plan has it, else one at the
        value's template path (shared by every value with the same scene and settings)."""
        exp = self.experiments[experiment]
        value = exp.value(label)
        planned = self.sources.get(exp.point_id(value, a_km, seed))
        if planned is not None:
            return self.runs[planned]
        return self._from_template(self.template_of[(experiment, label)], a_km, seed)

    def run_of(self, run_id: str) -> Run:
        """The run a run id names: a planned one, or a refined value's at a distance its plans added. KeyError
        for any other."""
        if run_id in self.runs:
            return self.runs[run_id]
        prefix, _, tail = run_id.partition("/a_km~")
        a_text, _, seed_text = tail.partition("/seed~")
        if prefix not in self.templates or not a_text.isdigit() or not seed_text.isdigit():
            raise KeyError(run_id)
        return self._from_template(prefix, int(a_text), int(seed_text))

    def _from_template(self, prefix: str, a_km: int, seed: int) -> Run:
        template = self.templates[prefix]
        scene = dataclasses.replace(template.scene, a_km=float(a_km), seed=seed)
        scene.validate()
        return Run(f"{prefix}/a_km~{a_km}/seed~{seed:02d}", scene, template.settings)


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


def _values(name: str, spec: Mapping[str, Any], top_a: tuple[tuple[int, ...], Refinement | None]) -> tuple[Value, ...]:
    exp_a = grid(spec["a_km"], f"experiments.{name}.a_km") if "a_km" in spec else top_a
    q_h = float(spec.get("q_H", DEFAULT_Q_H))
    if "values" not in spec:
        return (Value("all", {}, {}, exp_a[0], q_h, exp_a[1]),)
    out = []
    for k, item in enumerate(spec["values"]):
        where = f"experiments.{name}.values[{k}]"
        if isinstance(item, Mapping):
            a_km, refine = grid(item["a_km"], f"{where}.a_km") if "a_km" in item else exp_a
            out.append(
                Value(
                    str(item["label"]),
                    dict(item.get("set", {})),
                    dict(item.get("run", {})),
                    a_km,
                    float(item.get("q_H", q_h)),
                    refine,
                )
            )
        else:
            if "parameter" not in spec:
                raise ConfigError(
                    f"config key '{where}' = {item!r}: a plain value needs 'experiments.{name}.parameter' "
                    "(the scene key it sets), or write the value as {label, set}"
                )
            out.append(Value(label_of(item), {spec["parameter"]: item}, {}, exp_a[0], q_h, exp_a[1]))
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
    top_a = grid(cfg["a_km"])
    experiments: dict[str, Experiment] = {}
    survey = Survey(cfg, experiments)
    templates: dict[str, str] = {}  # value identity -> template prefix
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
            try:
                settings.require_accretion_window(scene)
            except ValueError as err:
                raise ConfigError(f"config key '{where}.run': {err}") from err
            # The identity of a run is its value's scene and settings plus (a_km, seed); validity does not depend
            # on the distance, and depends on the seed only through drawn radii (L, D_clump of a size distribution).
            value_identity = _identity(scene, settings)
            if value.refine is not None:
                _add_template(survey, templates, value_identity, exp, value, scene, settings)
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
    _check_table_needs(survey)
    return survey


def _add_template(
    survey: Survey,
    templates: dict[str, str],
    identity: str,
    exp: Experiment,
    value: Value,
    scene: Scene,
    settings: RunSettings,
) -> None:
    """Registers a refined value's template: the first value with its scene and settings names the path of the
    runs its plans add; a later one with the same identity shares them (and its Renyi grids and exponents)."""
    prefix = templates.get(identity)
    if prefix is None:
        prefix = exp.point_id(value, 0, 0).partition("/a_km~")[0]
        templates[identity] = prefix
        first = dataclasses.replace(scene, a_km=float(value.a_km[0]), seed=1)
        survey.templates[prefix] = Run(prefix, first, settings)
    else:
        shared = survey.templates[prefix]
        survey.templates[prefix] = dataclasses.replace(shared, settings=_with_renyi(shared.settings, settings))
    survey.template_of[(exp.name, value.label)] = prefix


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
            "refined": [v.label for v in exp.refined()],
            "seeds": exp.seeds,
        },
        sort_keys=True,
    )

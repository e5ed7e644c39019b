"""What things cost: two benchmarks of the standard scene, each timed as medians of repeated runs in one process
and reported with its ratio to a reference measured in the same process, so a shared or throttled machine shifts
all numbers alike.

* :func:`effect_costs` (``ringsim bench``): one effect switched at a time (gravity, friction and spins, the
  restitution law, sizes, the stepping scheme).
* :func:`accuracy_cost` (``ringsim bench --study accuracy``): every numerical knob over its values, the cost per
  orbit of the standard scene against the error each value makes, measured against the knob's most accurate
  value (or against an exact answer where one exists; :mod:`ringsim.studies.accuracy` holds the measures).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import statistics
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ringsim.diagnostics.measures import velocity_dispersions
from ringsim.provenance import cpu_model, software
from ringsim.scene import Friction, Gravity, Impacts, Scene, Sizes
from ringsim.simulation import Simulation
from ringsim.studies import accuracy

# --------------------------------------------------------------------------------------------------------------------
# What each effect costs


def variants(a_km: float) -> dict[str, Scene]:
    """Pairs that differ in one effect; 'standard' is the paper's standard case (gravity on, Bridges law) in paper
    mode (stepping "paper" whatever the scene default, so the table stays the paper mode's)."""
    base = Scene.standard(a_km=a_km, stepping="paper")
    no_gravity = dataclasses.replace(base, gravity=Gravity(law="none"))
    return {
        "standard": base,
        "gravity off": no_gravity,
        "gravity constant expansion": dataclasses.replace(base, gravity=Gravity(expansion="constant")),
        "friction on, k_f = 0": dataclasses.replace(base, friction=Friction(law="coulomb", k_f=0.0)),
        "friction on, k_f = 0.1": dataclasses.replace(base, friction=Friction(law="coulomb", k_f=0.1)),
        "constant eps_n = 0.5": dataclasses.replace(base, impacts=Impacts(restitution="constant", eps_n=0.5)),
        "stepping fast instead of paper": dataclasses.replace(base, stepping="fast"),
        "gravity off, friction on k_f = 0": dataclasses.replace(no_gravity, friction=Friction(law="coulomb")),
        "gravity off, size distribution q = 3": dataclasses.replace(
            no_gravity, sizes=Sizes(law="power_law", r_min=0.5, r_max=5.0, q=3.0)
        ),
    }


def time_run(scene: Scene, orbits: float) -> dict[str, float]:
    sim = Simulation(scene)
    start = time.perf_counter()
    sim.run(orbits)
    wall = time.perf_counter() - start
    c = sim.counters
    return {
        "s_per_orbit": wall / orbits,
        "impacts": c["impacts"],
        "contact_pairs": c["contact_pair_evaluations"],
        "gravity_pairs": c["gravity_pair_evaluations"],
    }


def effect_costs(a_km: float = 130_000.0, orbits: float = 0.2, repeats: int = 3) -> dict[str, Any]:
    """Median seconds per orbit of each variant (paper mode), interleaved over repeats. A variant the core refuses
    (a scheme not built into this core) gets its error message instead of numbers."""
    if not (math.isfinite(orbits) and orbits > 0):
        raise ValueError(f"--orbits {orbits!r} is not allowed: must be a number > 0")
    if repeats < 1:
        raise ValueError(f"--repeats {repeats!r} is not allowed: must be an integer >= 1")
    scenes = variants(a_km)
    samples: dict[str, list[dict[str, float]]] = {name: [] for name in scenes}
    failed: dict[str, str] = {}
    for _ in range(repeats):
        for name, scene in scenes.items():
            if name in failed:
                continue
            try:
                samples[name].append(time_run(scene, orbits))
            except (ValueError, RuntimeError) as err:
                failed[name] = str(err)
    rows: dict[str, dict[str, Any]] = {}
    for name, runs in samples.items():
        if name in failed:
            rows[name] = {"error": failed[name]}
        else:
            rows[name] = {**runs[0], "s_per_orbit": statistics.median(r["s_per_orbit"] for r in runs)}
    reference = {name: ("gravity off" if name.startswith("gravity off,") else "standard") for name in rows}
    for name, row in rows.items():
        row["relative_to"] = reference[name]
        if "error" not in row and "error" not in rows[reference[name]]:
            row["ratio"] = row["s_per_orbit"] / rows[reference[name]]["s_per_orbit"]
    return {
        "cpu": cpu_model(),
        "a_km": a_km,
        "orbits_per_run": orbits,
        "repeats": repeats,
        "mode": "paper",
        "variants": rows,
    }


def format_table(results: dict[str, Any]) -> str:
    lines = [
        f"effect costs, paper mode, a = {results['a_km']:g} km, median of {results['repeats']} runs of "
        f"{results['orbits_per_run']:g} orbits, CPU: {results['cpu']}",
        f"{'variant':40s} {'s/orbit':>9s} {'ratio':>7s}  relative to",
    ]
    for name, row in results["variants"].items():
        if "error" in row:
            lines.append(f"{name:40s} not measured: {row['error']}")
            continue
        ratio = f"{row['ratio']:7.3f}" if "ratio" in row else f"{'–':>7s}"
        lines.append(f"{name:40s} {row['s_per_orbit']:9.3f} {ratio}  {row['relative_to']}")
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------------------------------
# Accuracy against cost: the knobs and the error measures


MEASURES: dict[str, str] = {
    "eps_n": (
        "ε_n error: the largest |realised ε_n − Bridges law at the touch's normal speed| of head-on two-body impacts "
        "(along x, y and z at each impact speed) in the Hill frame, gravity off; against the exact target, so no "
        "setting is 0 by construction. The tidal and Coriolis terms act during a contact, an O(Ω/ω0) effect"
    ),
    "eps_n_change": (
        "ε_n change: the largest |realised ε_n − realised ε_n of the knob's most accurate value| over the same "
        "two-body impacts: the contact integration's own error, where the Hill-frame effect the two share cancels "
        "(ω0/Ω changes that effect, so its rows keep it); 0 at the most accurate value by construction"
    ),
    "energy": (
        "|ΔE/E| per orbit: the largest |E(t) − E(0)| of the energy integral (A.1) of a contact-free gravitating "
        "cluster (a 5 m body and three 0.5 m moons on retrograde epicycles, no impact, no boundary crossing, "
        "nothing dissipates) relative to the sum of the magnitudes of its terms, per orbit of run; against the exact "
        "answer 0"
    ),
    "aggregate_spin": (
        "aggregate spin error: the largest |ω_z/Ω − ω_z/Ω of the knob's most accurate value| over a run of a prepared "
        "aggregate (Fig. 13's measure: 40 spheres of 1 m at 180 000 km, started synchronous with a libration of "
        "0.02, friction off, spin from the angular momentum); 0 at the most accurate value by construction"
    ),
    "c_total": (
        "c_total deviation: |⟨c_total⟩ − ⟨c_total⟩ of the knob's most accurate value| / the latter, the mean over "
        "the timed runs of the standard scene from its seed's initial conditions (a short-term trajectory "
        "deviation, not the steady-state difference the survey's omega0 and gravity_dt experiments measure); 0 at "
        "the most accurate value by construction"
    ),
}
# The measures defined against the most accurate value.
RELATIVE_TO_REFERENCE = ("eps_n_change", "aggregate_spin", "c_total")

_IMPACTS_WITHOUT_GRAVITY = (
    "gravity is off in the two-body impacts (they measure the contact integration), so the gravity knobs do not act "
    "on them"
)
# Why a measure is not taken for a knob, by measure.
SKIPPED: dict[str, str] = {
    "eps_n": _IMPACTS_WITHOUT_GRAVITY,
    "eps_n_change": _IMPACTS_WITHOUT_GRAVITY,
    "energy": (
        "the contact-free cluster has no contact for ω0/Ω, the steps per impact or the contact integrator to act on "
        "(the first two only set the RK4 step, which divides ΔT either way); the contacts' accuracy is the ε_n error"
    ),
    "aggregate_spin": (
        "the prepared aggregate measures the gravity expansion (Fig. 13); a run costs ∝ ω0/Ω × steps per impact "
        "(8 times the default's at ω0/Ω = 3200), and the contacts' accuracy is the ε_n error; the settled body's "
        "contacts begin slower than v_c (elastic under the Bridges law), so no onset is damped: the split takes plain "
        "RK4's steps and the catch-up differs from them only by the elastic spring's part of a step"
    ),
}


@dataclass(frozen=True)
class Knob:
    """A numerical setting: the scene key it sets, its values, the most accurate of them (`reference`) and the error
    measures that apply to it."""

    name: str
    label: str
    parameter: str
    values: tuple[Any, ...]
    reference: Any
    measures: tuple[str, ...]

    def default(self) -> Any:
        """The scene's default value (Scene.standard()), paper mode for the stepping scheme."""
        if self.parameter == "stepping":
            return "paper"
        node: Any = Scene.standard()
        for part in self.parameter.split("."):
            node = getattr(node, part)
        return node

    def overrides(self, value: Any) -> dict[str, Any]:
        """The scene keys that set `value`; {} for the default (the baseline scene itself)."""
        if value == self.default():
            return {}
        return {self.parameter: value}


KNOBS: tuple[Knob, ...] = (
    Knob(
        "omega0_over_omega",
        "ω0/Ω",
        "impacts.omega0_over_omega",
        (100.0, 200.0, 400.0, 800.0, 1600.0, 3200.0),
        3200.0,  # the stiffest springs: closest to the hard spheres the soft contacts stand for
        ("eps_n", "eps_n_change", "c_total"),
    ),
    Knob(
        "steps_per_impact",
        "RK4 steps per impact",
        "steps_per_impact",
        (10.0, 25.0, 50.0, 100.0, 200.0),  # 10: the fewest a scene accepts
        200.0,
        ("eps_n", "eps_n_change", "c_total"),
    ),
    Knob(
        "dt_orbits",
        "ΔT [orbits]",
        "gravity.dt_orbits",
        (0.0005, 0.001, 0.0025, 0.005, 0.01),
        0.0005,
        ("energy", "aggregate_spin", "c_total"),
    ),
    Knob(
        "expansion",
        "gravity expansion",
        "gravity.expansion",
        ("constant", "linear"),
        "linear",
        ("energy", "aggregate_spin", "c_total"),
    ),
    Knob(
        "stepping",
        "stepping scheme",
        "stepping",
        ("paper", "fast"),
        "paper",  # the reference every speed-up is validated against (docs/performance.md)
        ("eps_n", "eps_n_change", "energy", "aggregate_spin", "c_total"),
    ),
    Knob(
        "precision",
        "gravity precision",
        "gravity.precision",
        ("double", "mixed"),
        "double",
        ("energy", "aggregate_spin", "c_total"),
    ),
    Knob(
        "integrator",
        "contact integrator",
        "integrator",
        ("rk4_split", "rk4_onset", "rk4"),
        "rk4_split",  # RK4 split at damped onsets: every contact starts on a step boundary, resolved by all stages
        ("eps_n", "eps_n_change", "c_total"),
    ),
)
KNOB_NAMES = tuple(k.name for k in KNOBS)
COLUMNS = (
    "knob",
    "value",
    "default",
    "s_per_orbit",
    "ratio",
    "pair_evaluations_per_orbit",
    "errors.eps_n",
    "errors.eps_n_change",
    "errors.energy",
    "errors.aggregate_spin",
    "errors.c_total",
)
# The paper's accretion runs (Karjalainen & Salo 2004, section 3): 20 seeds of 50 orbits per point.
PAPER_SEEDS, PAPER_ORBITS = 20, 50.0


@dataclass(frozen=True)
class AccuracySettings:
    """How big the study is. a_km: km, the standard scene's distance. orbits: length of each timed run of the
    standard scene; repeats: timed runs per setting, interleaved (the median is reported); samples: c_total samples
    over each run. speeds: m/s, the two-body impact speeds. energy_orbits, aggregate_orbits: length of the
    cluster and aggregate runs. knobs: which knobs to study."""

    size: str = "quick"
    a_km: float = 130_000.0
    orbits: float = 0.05
    repeats: int = 3
    samples: int = 10
    speeds: tuple[float, ...] = (2e-4, 1e-3, 5e-3)
    energy_orbits: float = 2.0
    aggregate_orbits: float = 1.5
    knobs: tuple[str, ...] = KNOB_NAMES

    def validate(self) -> None:
        """Raises ValueError naming the first bad setting."""
        positive = {
            "a_km": self.a_km,
            "orbits": self.orbits,
            "energy_orbits": self.energy_orbits,
            "aggregate_orbits": self.aggregate_orbits,
        }
        for name, value in positive.items():
            if (
                isinstance(value, bool)
                or not isinstance(value, int | float)
                or not (math.isfinite(value) and value > 0)
            ):
                raise ValueError(f"accuracy study setting {name} = {value!r} is not allowed: must be a number > 0")
        for name, count in (("repeats", self.repeats), ("samples", self.samples)):
            if isinstance(count, bool) or not isinstance(count, int) or count < 1:
                raise ValueError(f"accuracy study setting {name} = {count!r} is not allowed: must be an integer >= 1")
        if not self.speeds or not all(isinstance(v, int | float) and math.isfinite(v) and v > 0 for v in self.speeds):
            raise ValueError(f"accuracy study setting speeds = {self.speeds!r} is not allowed: numbers > 0 (m/s)")
        if not self.knobs:
            raise ValueError("accuracy study setting knobs is empty: name at least one of " + ", ".join(KNOB_NAMES))
        for name in self.knobs:
            if name not in KNOB_NAMES:
                raise ValueError(f"unknown knob {name!r}: one of {', '.join(KNOB_NAMES)}")

    @property
    def aggregate(self) -> accuracy.AggregateSetup:
        return accuracy.AggregateSetup(orbits=self.aggregate_orbits, every=min(0.05, self.aggregate_orbits / 2))

    @property
    def cluster(self) -> accuracy.ClusterSetup:
        return accuracy.ClusterSetup(orbits=self.energy_orbits, every=min(0.05, self.energy_orbits / 2))


# Sizes: smoke checks the plumbing in seconds; quick (the quick survey's) stays within ~3 minutes of a 2 GHz core;
# full (the paper survey's) times longer runs, more often, and follows the cluster and aggregate longer.
SIZES: dict[str, AccuracySettings] = {
    "smoke": AccuracySettings(
        size="smoke", orbits=0.002, repeats=3, samples=2, speeds=(1e-3,), energy_orbits=0.2, aggregate_orbits=0.1
    ),
    "quick": AccuracySettings(size="quick"),
    "full": AccuracySettings(
        size="full",
        orbits=0.2,
        repeats=5,
        samples=20,
        speeds=(2e-4, 5e-4, 1e-3, 2e-3, 5e-3),
        energy_orbits=10.0,
        aggregate_orbits=3.0,
    ),
}


def settings_for(size: str, **overrides: Any) -> AccuracySettings:
    """The settings of a size with some replaced (None leaves a setting as the size has it)."""
    if size not in SIZES:
        raise ValueError(f"unknown study size {size!r}: one of {', '.join(SIZES)}")
    given = {k: v for k, v in overrides.items() if v is not None}
    try:
        settings = dataclasses.replace(SIZES[size], **given)
    except TypeError as err:
        raise ValueError(f"accuracy study settings: {err}") from err
    settings.validate()
    return settings


# --------------------------------------------------------------------------------------------------------------------
# Accuracy against cost: the study


@dataclass
class _Variant:
    """One distinct setting: the baseline with `overrides`; its timed samples and measures, or why it failed."""

    overrides: dict[str, Any]
    scene: Scene
    timings: list[dict[str, Any]] = field(default_factory=list)
    measures: dict[str, Any] = field(default_factory=dict)
    failed: str | None = None


def _key(overrides: Mapping[str, Any]) -> str:
    return json.dumps(dict(overrides), sort_keys=True)


def _fingerprint(sim: Simulation) -> str:
    """A hash of the final state: equal fingerprints mean bit-identical trajectories."""
    digest = hashlib.sha256(np.ascontiguousarray(sim.positions).tobytes())
    digest.update(np.ascontiguousarray(sim.velocities).tobytes())
    return digest.hexdigest()[:16]


def _timed_run(scene: Scene, orbits: float, samples: int, sample_c: bool) -> dict[str, Any]:
    """One timed run of `orbits` in `samples` equal chunks of steps. The time is the core's own (inside advance), so
    sampling c_total between the chunks costs nothing that is counted."""
    sim = Simulation(scene)
    d = sim.derived
    steps = max(samples, int(round(orbits * d["period"] / d["dt"])))
    bounds = np.linspace(0, steps, samples + 1).round().astype(int)
    c_total = []
    for start, stop in zip(bounds[:-1], bounds[1:], strict=True):
        sim.advance(int(stop - start))
        if sample_c:
            c_total.append(velocity_dispersions(sim.positions, sim.velocities, d["Omega"])["c_total"])
    c = sim.counters
    run_orbits = steps * d["dt"] / d["period"]
    return {
        "orbits": run_orbits,
        "s_per_orbit": c["wall_seconds"] / run_orbits,
        "contact_pairs": c["contact_pair_evaluations"],
        "gravity_pairs": c["gravity_pair_evaluations"],
        "impacts": c["impacts"],
        "c_total_mean": float(np.mean(c_total)) if c_total else math.nan,
        "fingerprint": _fingerprint(sim),
    }


def _measure(variant: _Variant, measure: str, settings: AccuracySettings) -> Any:
    """The raw result of one error measure of one setting (cached on the variant)."""
    if measure == "eps_n_change":
        return _measure(variant, "eps_n", settings)  # the same impacts, compared with the reference's
    if measure not in variant.measures:
        if measure == "eps_n":
            variant.measures[measure] = accuracy.restitution_errors(variant.scene, settings.speeds)
        elif measure == "energy":
            variant.measures[measure] = accuracy.energy_error(variant.scene, settings.cluster)
        elif measure == "aggregate_spin":
            setup = settings.aggregate
            variant.measures[measure] = accuracy.aggregate_run(accuracy.aggregate_scene(variant.scene, setup), setup)
        elif measure == "c_total":
            variant.measures[measure] = variant.timings[0]["c_total_mean"]
        else:
            raise ValueError(f"unknown measure {measure!r}")
    return variant.measures[measure]


def _error(measure: str, raw: Any, reference: Any) -> float:
    if measure == "eps_n":
        return float(raw["max_error"])
    if measure == "eps_n_change":
        return max(abs(a["eps"] - b["eps"]) for a, b in zip(raw["impacts"], reference["impacts"], strict=True))
    if measure == "energy":
        return float(raw["error"])
    if measure == "aggregate_spin":
        return float(np.max(np.abs(raw.spin - reference.spin)))
    if measure == "c_total":
        return abs(float(raw) - float(reference)) / float(reference)
    raise ValueError(f"unknown measure {measure!r}")


def _measured(measure: str, raw: Any) -> dict[str, Any]:
    """What a measure saw, for the JSON beside its error."""
    if measure == "eps_n":
        return {"eps_n_impacts": raw["impacts"]}
    if measure == "eps_n_change":
        return {}  # the impacts are eps_n's
    if measure == "energy":
        return {"energy_final_relative": raw["final"], "energy_scale_J": raw["scale"]}
    if measure == "aggregate_spin":
        return {
            "aggregate_spin_max_deviation": raw.spin_deviation,
            "aggregate_spin_final": float(raw.spin[-1]),
        }
    return {"c_total_mean_m_s": float(raw)}


def survey_core_hours(plan: Any, s_per_orbit: Mapping[str, float], reference: Scene) -> dict[str, Any]:
    """Core-hours of a survey plan (:class:`ringsim.survey.plan.Survey`) with the planner's cost model rescaled to
    measured costs: hours(mode) = Σ_runs model_seconds(run) × s_per_orbit[mode] / model_seconds(reference, 1 orbit)
    / 3600. The model gives each run's cost relative to the reference scene (N, ω0/Ω, ΔT, orbits); the measurement
    fixes the absolute scale on this machine, per stepping mode."""
    from ringsim.survey.cost import model_seconds

    model_total = plan.model_seconds()
    model_reference = model_seconds(reference, 1.0)
    return {
        "runs": len(plan.runs),
        "label": plan.label,
        "model_core_hours": model_total / 3600.0,
        "model_s_per_orbit_reference": model_reference,
        "measured_s_per_orbit": dict(s_per_orbit),
        "core_hours": {mode: model_total * s / model_reference / 3600.0 for mode, s in s_per_orbit.items()},
        "formula": (
            "core-hours = Σ over the survey's runs of model_seconds(run) × (measured s/orbit of the standard scene in "
            "that mode) / model_seconds(standard scene, 1 orbit) / 3600"
        ),
    }


def accuracy_cost(
    settings: AccuracySettings | None = None,
    survey_plan: Any = None,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """The accuracy-versus-cost study (see the module docstring and MEASURES). The timed scene is the standard one in
    paper mode ("the default"); each knob value changes one key of it. survey_plan: a planned survey whose core-hours
    to estimate from the measured costs (paper and, if measured, fast stepping)."""
    settings = settings or SIZES["quick"]
    settings.validate()
    say = progress or (lambda _text: None)
    started = time.perf_counter()
    baseline = Scene.standard(a_km=settings.a_km, stepping="paper")
    knobs = [k for k in KNOBS if k.name in settings.knobs]

    found: dict[str, _Variant] = {}
    plan: list[tuple[Knob, Any, _Variant]] = []
    for knob in knobs:
        for value in knob.values:
            over = knob.overrides(value)
            key = _key(over)
            if key not in found:
                try:
                    scene = baseline.with_values(over)
                    scene.validate()
                    found[key] = _Variant(over, scene)
                except ValueError as err:
                    found[key] = _Variant(over, baseline, failed=str(err))
            plan.append((knob, value, found[key]))
    default = found.setdefault(_key({}), _Variant({}, baseline))

    # Cost: every distinct setting once per repeat, in turn, so drifts of the machine hit all alike.
    for repeat in range(settings.repeats):
        for variant in found.values():
            if variant.failed:
                continue
            try:
                variant.timings.append(_timed_run(variant.scene, settings.orbits, settings.samples, repeat == 0))
            except (ValueError, RuntimeError) as err:
                variant.failed = f"the core refused it: {err}"
        say(f"timed runs: repeat {repeat + 1} of {settings.repeats} done ({time.perf_counter() - started:.0f} s)")
    if default.failed:
        raise RuntimeError(f"the default setting could not run: {default.failed}")
    base_cost = statistics.median(t["s_per_orbit"] for t in default.timings)

    rows: list[dict[str, Any]] = []
    for knob, value, variant in plan:
        reference = found[_key(knob.overrides(knob.reference))]
        row: dict[str, Any] = {
            "knob": knob.name,
            "label": knob.label,
            "parameter": knob.parameter,
            "value": value,
            "default": value == knob.default(),
            "most_accurate": value == knob.reference,
            "errors": {m: None for m in MEASURES},
            "measured": {},
        }
        if variant.failed:
            row["not_measured"] = variant.failed
            rows.append(row)
            continue
        first = variant.timings[0]
        row.update(
            s_per_orbit=statistics.median(t["s_per_orbit"] for t in variant.timings),
            s_per_orbit_samples=[t["s_per_orbit"] for t in variant.timings],
            pair_evaluations_per_orbit=(first["contact_pairs"] + first["gravity_pairs"]) / first["orbits"],
            contact_pair_evaluations_per_orbit=first["contact_pairs"] / first["orbits"],
            gravity_pair_evaluations_per_orbit=first["gravity_pairs"] / first["orbits"],
            impacts_per_orbit=first["impacts"] / first["orbits"],
        )
        row["ratio"] = row["s_per_orbit"] / base_cost
        if variant is not default and first["fingerprint"] == default.timings[0]["fingerprint"]:
            # A value that changes nothing: e.g. a scheme accepted by validation but not yet built into the core.
            row["same_trajectory_as_default"] = True
        for measure in knob.measures:
            if reference.failed:
                continue
            try:
                raw = _measure(variant, measure, settings)
                ref = _measure(reference, measure, settings) if measure in RELATIVE_TO_REFERENCE else None
            except (ValueError, RuntimeError) as err:
                row["measured"][f"{measure}_failed"] = str(err)
                continue
            row["errors"][measure] = _error(measure, raw, ref)
            row["measured"].update(_measured(measure, raw))
        rows.append(row)
        say(f"{knob.name} = {value}: measured ({time.perf_counter() - started:.0f} s)")

    not_measured = [
        {"what": measure, "knobs": [k.name for k in knobs if measure not in k.measures], "why": why}
        for measure, why in SKIPPED.items()
    ]
    not_measured = [n for n in not_measured if n["knobs"]]
    run_hours = [PAPER_SEEDS * PAPER_ORBITS * r["s_per_orbit"] / 3600.0 for r in rows if "s_per_orbit" in r]
    not_measured.append(
        {
            "what": "accretion outcome",
            "knobs": [k.name for k in knobs],
            "why": (
                f"whether and where accretion begins rests on {PAPER_SEEDS} seeds of {PAPER_ORBITS:g} orbits per "
                f"distance (the paper's runs): at the measured costs that is {min(run_hours):.2g}-{max(run_hours):.2g} "
                f"core-hours per setting and distance, {sum(run_hours):.3g} for this study's {len(run_hours)} rows "
                "at one distance, beyond a benchmark; the survey's omega0, gravity_dt and particles experiments "
                "(Table 1) measure it for ω0/Ω, ΔT and N (the report's table of the accretion outcome against each "
                "knob), ringsim validate-fast for the stepping scheme"
            ),
        }
    )

    results: dict[str, Any] = {
        "study": "accuracy",
        "size": settings.size,
        "cpu": cpu_model(),
        "software": software(),
        "a_km": settings.a_km,
        "mode": "paper",
        "settings": {
            **{k: v for k, v in dataclasses.asdict(settings).items() if k != "knobs"},
            "knobs": list(settings.knobs),
            "aggregate": dataclasses.asdict(settings.aggregate),
            "cluster": dataclasses.asdict(settings.cluster),
            "timed_scene": "the standard scene (Scene.standard) at a_km, stepping paper, from its seed's particles",
        },
        "default_s_per_orbit": base_cost,
        "columns": list(COLUMNS),
        "measures": dict(MEASURES),
        "knobs": [
            {
                "knob": k.name,
                "label": k.label,
                "parameter": k.parameter,
                "values": list(k.values),
                "default": k.default(),
                "most_accurate": k.reference,
                "measures": list(k.measures),
            }
            for k in knobs
        ],
        "rows": rows,
        "not_measured": not_measured,
    }
    if survey_plan is not None:
        costs = {"paper": base_cost}
        fast = found.get(_key({"stepping": "fast"}))
        if fast is not None and not fast.failed and fast.timings:
            costs["fast"] = statistics.median(t["s_per_orbit"] for t in fast.timings)
        results["survey_estimate"] = survey_core_hours(survey_plan, costs, baseline)
    results["wall_seconds"] = time.perf_counter() - started
    return results


def _num(x: Any, fmt: str = ".2e") -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    return format(x, fmt)


def _value_text(value: Any) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def format_accuracy_table(results: Mapping[str, Any]) -> str:
    """The study as a plain-text table: one row per knob value, * the default, ~ the most accurate value."""
    s = results["settings"]
    lines = [
        f"accuracy against cost ({results['size']} size), the standard scene at a = {results['a_km']:g} km in paper "
        f"mode: median of {s['repeats']} interleaved runs of {s['orbits']:g} orbits; CPU: {results['cpu']}",
        f"{'knob':22s} {'value':>22s} {'':2s} {'s/orbit':>8s} {'ratio':>6s} {'pairs/orbit':>11s} {'eps_n err':>9s} "
        f"{'eps_n chg':>9s} {'|dE/E|/orb':>10s} {'spin err':>9s} {'c_tot dev':>9s}",
    ]
    for row in results["rows"]:
        mark = ("*" if row["default"] else " ") + ("~" if row["most_accurate"] else " ")
        head = f"{row['label'][:22]:22s} {_value_text(row['value'])[:22]:>22s} {mark}"
        if "not_measured" in row:
            lines.append(f"{head} not measured: {row['not_measured']}")
            continue
        e = row["errors"]
        line = (
            f"{head} {row['s_per_orbit']:8.3f} {row['ratio']:6.2f} {row['pair_evaluations_per_orbit']:11.3e} "
            f"{_num(e['eps_n']):>9s} {_num(e['eps_n_change']):>9s} {_num(e['energy']):>10s} "
            f"{_num(e['aggregate_spin']):>9s} {_num(e['c_total']):>9s}"
        )
        if row.get("same_trajectory_as_default"):
            line += "  (= default's trajectory)"
        lines.append(line)
    lines.append("* default, ~ most accurate (the reference of the relative errors); – not measured:")
    for item in results["not_measured"]:
        lines.append(f"  {item['what']} for {', '.join(item['knobs'])}: {item['why']}")
    for name in MEASURES:
        lines.append(f"  {name}: {results['measures'][name]}")
    est = results.get("survey_estimate")
    if est:
        hours = ", ".join(f"{mode} {h:,.0f}" for mode, h in est["core_hours"].items())
        lines.append(
            f"{est['label']} ({est['runs']:,} runs): estimated core-hours on this CPU: {hours} "
            f"(the planner's model alone: {est['model_core_hours']:,.0f}); {est['formula']}"
        )
    lines.append(f"study wall time {results['wall_seconds']:.0f} s")
    return "\n".join(lines)


def knob_rows(results: Mapping[str, Any], knob: str) -> list[dict[str, Any]]:
    """The rows of one knob, in the order of its values."""
    return [r for r in results["rows"] if r["knob"] == knob]

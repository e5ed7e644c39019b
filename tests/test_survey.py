"""ringsim.survey.plan: a survey configuration validated with messages that name the key, its grids, the typed run
paths, and the sharing of identical runs between experiments (config/smoke.yaml, config.yaml, paper.yaml)."""

from __future__ import annotations

import copy
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import yaml

from ringsim.run.runner import RunSettings
from ringsim.scene import Scene
from ringsim.survey import plan as survey
from ringsim.survey.plan import ConfigError, Run

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = ROOT / "config" / "schema.yaml"


def read_config(name: str) -> dict[str, Any]:
    return yaml.safe_load((ROOT / "config" / f"{name}.yaml").read_text(encoding="utf-8"))


SMOKE = read_config("smoke")


def plan_config(config: dict[str, Any]) -> survey.Survey:
    return survey.plan(survey.validate_config(config, SCHEMA))


@pytest.fixture(scope="module")
def smoke() -> survey.Survey:
    return plan_config(copy.deepcopy(SMOKE))


# --------------------------------------------------------------------------------------------------------------------
# Invalid configurations: one key of config/smoke.yaml changed per case


def _set(*path: Any, value: Any) -> Callable[[dict[str, Any]], None]:
    def apply(config: dict[str, Any]) -> None:
        node = config
        for part in path[:-1]:
            node = node[part]
        node[path[-1]] = value

    return apply


def _drop(*path: Any) -> Callable[[dict[str, Any]], None]:
    def apply(config: dict[str, Any]) -> None:
        node = config
        for part in path[:-1]:
            node = node[part]
        del node[path[-1]]

    return apply


EXP = "experiments"
INVALID: list[tuple[str, Callable[[dict[str, Any]], None], list[str]]] = [
    ("seeds_zero", _set("seeds", value=0), ["'seeds'", "minimum of 1"]),
    ("seeds_not_integer", _set("seeds", value=2.5), ["'seeds'", "integer"]),
    ("value_is_a_list", _set(EXP, "omega0", "values", 1, value=[1]), ["'experiments.omega0.values[1]'"]),
    (
        "value_out_of_range",
        _set(EXP, "omega0", "values", 1, value=-5),
        ["'experiments.omega0.values[1]'", "impacts.omega0_over_omega", "-5"],
    ),
    ("orbits_negative", _set("run", "orbits", value=-1), ["'run.orbits'", "-1"]),
    ("orbits_not_a_number", _set("run", "orbits", value="many"), ["'run.orbits'", "'many'"]),
    (
        "experiment_orbits_negative",
        _set(EXP, "aggregates", "run", "orbits", value=-3),
        ["'experiments.aggregates.run.orbits'", "-3"],
    ),
    ("a_km_below_range", _set("a_km", value=[10]), ["'a_km[0]'", "less than the minimum of 60000"]),
    (
        "a_km_coarse_off_the_resolution",
        _set("a_km", value={"coarse": [120000, 128500], "resolution": 1000}),
        ["'a_km'", "[128500] not on the 1000 km grid from 120000 km"],
    ),
    (
        "a_km_resolution_zero",
        _set("a_km", value={"coarse": [120000, 128000], "resolution": 0}),
        ["'a_km.resolution'", "less than the minimum of 1"],
    ),
    (
        "a_km_refinement_needs_a_resolution",
        _set("a_km", value={"coarse": [120000, 128000]}),
        ["'a_km'", "'resolution' is a required property"],
    ),
    (
        "a_km_range_backwards",
        _set("a_km", value={"start": 150000, "stop": 140000, "step": 1000}),
        ["'a_km'", "stop must be >= start"],
    ),
    (
        "value_a_km_range_backwards",
        _set(EXP, "density", "values", 1, "a_km", value={"start": 200000, "stop": 190000, "step": 1000}),
        ["'experiments.density.values[1].a_km'", "stop must be >= start"],
    ),
    (
        "experiment_set_unknown_scene_key",
        _set(EXP, "friction", "set", value={"friction.bogus": 1}),
        ["'experiments.friction.set'", "friction.bogus"],
    ),
    (
        "value_set_unknown_scene_key",
        _set(EXP, "friction", "values", 1, "set", "friction.bogus", value=1),
        ["'experiments.friction.values[1].set'", "friction.bogus"],
    ),
    ("scene_unknown_key", _set("scene", "bogus", value=1), ["'scene'", "bogus"]),
    (
        "eq11_experiment_r_grav",
        _set(EXP, "gravity_dt", "set", value={"gravity.r_grav": 40.0}),
        ["experiments.gravity_dt", "gravity.r_grav", "eq. (11)"],
    ),
    (
        "eq11_value_r_grav",
        _set(EXP, "particles", "values", 1, "set", "gravity.r_grav", value=40.0),
        ["'experiments.particles.values[1]'", "gravity.r_grav", "eq. (11)"],
    ),
    (
        "eq11_standard_r_grav",
        _set("scene", "gravity.r_grav", value=100.0),
        ["experiments.standard", "gravity.r_grav", "eq. (11)"],
    ),
    ("unknown_experiment", _set(EXP, "bogus", value={}), ["'experiments'", "'bogus' was unexpected"]),
    ("missing_experiment", _drop(EXP, "friction"), ["'experiments'", "'friction' is a required property"]),
    ("missing_label", _drop("label"), ["'label' is a required property"]),
    ("unknown_survey_kind", _set("survey", value="full"), ["'survey'", "'full'"]),
    (
        "label_with_slash",
        _set(EXP, "friction", "values", 1, "label", value="a/b"),
        ["'experiments.friction.values[1].label'", "a/b"],
    ),
    (
        "duplicate_labels",
        _set(EXP, "friction", "values", 1, "label", value="0"),
        ["'experiments.friction.values'", "['0', '0']", "repeat"],
    ),
    (
        "plain_value_without_parameter",
        _drop(EXP, "gravity_dt", "parameter"),
        ["'experiments.gravity_dt.values[0]'", "experiments.gravity_dt.parameter"],
    ),
    ("values_without_dim", _drop(EXP, "friction", "dim"), ["'experiments.friction.dim'", "missing"]),
    ("sample_every_beyond_orbits", _set("run", "sample_every", value=5), ["sample_every", "(0, orbits]"]),
    ("audit_not_a_boolean", _set("run", "audit", value="yes"), ["'run.audit'", "'yes'"]),
    # what Table 4 reads, refused at planning rather than after every run (issue 27)
    (
        "sizes_without_the_power_law_table4_reads",
        _set(EXP, "sizes", "values", 1, "label", value="q3"),
        ["'experiments.sizes.values'", "Table 4", "'power_law'", "['identical', 'q3']"],
    ),
    (
        "table4_value_not_a_power_law",
        _set(EXP, "sizes", "values", 1, "set", value={"tau": 0.3}),
        ["'experiments.sizes.values'", "sizes.law = 'identical'", "power_law"],
    ),
]


def test_a_survey_can_audit_its_runs() -> None:
    """run.audit (fast mode's audit) reaches every planned run's settings; off by default."""
    config = copy.deepcopy(SMOKE)
    assert not any(r.settings.audit for r in plan_config(config).runs.values())
    config["run"]["audit"] = True
    assert all(r.settings.audit for r in plan_config(config).runs.values())


def test_smoke_config_itself_plans(smoke: survey.Survey) -> None:
    """The cases below change one key of a configuration that is itself valid."""
    assert smoke.label == "smoke survey"
    assert list(smoke.experiments)[0] == "standard"
    assert set(smoke.experiments) == set(SMOKE["experiments"])


@pytest.mark.parametrize(("mutate", "expected"), [c[1:] for c in INVALID], ids=[c[0] for c in INVALID])
def test_invalid_config_names_the_key(mutate: Callable[[dict[str, Any]], None], expected: list[str]) -> None:
    config = copy.deepcopy(SMOKE)
    mutate(config)
    with pytest.raises(ConfigError) as info:
        plan_config(config)
    message = str(info.value)
    for text in expected:
        assert text in message, f"{text!r} not in the message:\n{message}"


def test_validate_fills_defaults_without_touching_the_input() -> None:
    config = copy.deepcopy(SMOKE)
    del config["bootstrap"]
    filled = survey.validate_config(config, SCHEMA)
    assert "bootstrap" not in config
    assert filled["bootstrap"] == {"samples": 2000, "confidence": 0.68, "seed": 1}
    assert filled["run"]["sample_every"] == 0.1 and filled["run"]["orbits"] == 2.5
    assert filled["experiments"]["aggregates"]["run"] == {"orbits": 3}  # experiments inherit: no defaults there


# --------------------------------------------------------------------------------------------------------------------
# Grids, labels, run ids


def test_distances_list_and_range() -> None:
    assert survey.distances([140000, 170000]) == [140000, 170000]
    assert survey.distances({"start": 120000, "stop": 123000, "step": 1000}) == [120000, 121000, 122000, 123000]
    assert survey.distances({"start": 120000, "stop": 122500, "step": 1000}) == [120000, 121000, 122000]
    assert survey.distances({"start": 130000, "stop": 130000, "step": 1000}) == [130000]
    assert all(type(a) is int for a in survey.distances([140000.0]))


@pytest.mark.parametrize(
    ("value", "label"),
    [
        (400, "400"),
        (0.001, "0.001"),
        (0.005, "0.005"),
        (400.0, "400.0"),
        (0.1, "0.1"),
        ("bridges", "bridges"),
        (True, "true"),
        (1e-5, "1e-05"),
    ],
)
def test_label_of(value: Any, label: str) -> None:
    assert survey.label_of(value) == label


def test_plain_values_keep_their_yaml_type(smoke: survey.Survey) -> None:
    omega0 = smoke.experiments["omega0"]
    assert [v.label for v in omega0.values] == ["100", "200"]
    assert omega0.values[1].overrides == {"impacts.omega0_over_omega": 200}
    assert type(omega0.values[1].overrides["impacts.omega0_over_omega"]) is int
    assert [v.label for v in smoke.experiments["gravity_dt"].values] == ["0.001", "0.005"]
    run = smoke.runs["omega0/omega0_over_omega~200/a_km~170000/seed~02"]
    assert run.scene.impacts.omega0_over_omega == 200
    assert run.scene.a_km == 170000.0 and run.scene.seed == 2


def test_run_ids_and_paths() -> None:
    config = copy.deepcopy(SMOKE)
    config["seeds"] = 3
    plan = plan_config(config)
    run = plan.runs["friction/k_f~0.1/a_km~140000/seed~03"]
    assert run.run_id == "friction/k_f~0.1/a_km~140000/seed~03"
    assert run.path == "results/runs/friction/k_f~0.1/a_km~140000/seed~03.nc"
    assert run.scene.friction.law == "coulomb" and run.scene.friction.k_f == 0.1 and run.scene.seed == 3
    assert plan.runs["standard/a_km~170000/seed~01"].path == "results/runs/standard/a_km~170000/seed~01.nc"
    assert "aggregates/a_km~170000/seed~01" in plan.runs  # no <dim>~<value> level without values
    # the snapshot scene (N = 80, R_grav = 12 m) is the particles experiment's: run once, kept at both q_H
    assert plan.sources["snapshots/a_km~140000/seed~01"] == "particles/n_particles~80/a_km~140000/seed~01"
    assert set(plan.runs["particles/n_particles~80/a_km~140000/seed~01"].settings.renyi_q) >= {5.0, 6.5}
    assert "density/rho_eps~450_bridges/a_km~214000/seed~03" in plan.runs  # a value's own distances
    pattern = re.compile(r"^[a-z_0-9]+(/[a-z_0-9]+~[A-Za-z0-9._+-]+)?/a_km~[0-9]+/seed~[0-9]{2}$")
    assert all(pattern.match(run_id) for run_id in plan.runs), [r for r in plan.runs if not pattern.match(r)]
    exp = plan.experiments["friction"]
    assert len(list(exp.points())) == 2 * 2 * 3
    files = plan.run_files("friction")
    assert len(files) == 12
    assert files[0] == "results/runs/standard/a_km~140000/seed~01.nc"  # k_f = 0 is the standard run
    assert files[-1] == "results/runs/friction/k_f~0.1/a_km~170000/seed~03.nc"


# --------------------------------------------------------------------------------------------------------------------
# Identical runs are simulated once

# The knob experiments' values that are the standard scene's own (50 RK4 steps per impact, fast stepping, the
# catch-up integrator, linear gravity in double precision) in every configuration.
KNOB_TWINS: dict[tuple[str, str], tuple[str, str]] = {
    ("steps_per_impact", "50"): ("standard", "all"),
    ("stepping", "fast"): ("standard", "all"),
    ("integrator", "rk4_onset"): ("standard", "all"),
    ("gravity_expansion", "linear"): ("standard", "all"),
    ("gravity_precision", "double"): ("standard", "all"),
}
# Which value of each experiment of config/smoke.yaml is the same simulation as another experiment's (reasoned
# from the configuration by hand): the standard scene has omega0/Omega = 100, dT = 0.001 orbits, N = 50 with
# R_grav = 10 m and q_H = 5, Bridges restitution, no friction, identical sizes, tau = 0.25, rho = 900 kg m^-3.
# The snapshots (N = 80, R_grav = 12 m) are particles' N = 80 at seed 1 (its q_H only adds a Renyi exponent).
SMOKE_TWINS: dict[tuple[str, str], tuple[str, str]] = {
    ("omega0", "100"): ("standard", "all"),
    ("gravity_dt", "0.001"): ("standard", "all"),
    ("particles", "50"): ("standard", "all"),
    ("restitution", "bridges"): ("standard", "all"),
    ("friction", "0"): ("standard", "all"),
    ("sizes", "identical"): ("standard", "all"),
    ("optical_depth", "0.25"): ("standard", "all"),
    ("density", "900_bridges"): ("standard", "all"),
    ("snapshots", "all"): ("particles", "80"),
    **KNOB_TWINS,
}


def expected_points(config: dict[str, Any]) -> dict[tuple[str, str], set[tuple[int, int]]]:
    """(experiment, label) -> {(a_km, seed)} read from the YAML without ringsim.survey.plan."""

    def grid(spec: Any) -> list[int]:
        if isinstance(spec, dict):
            return list(range(spec["start"], spec["stop"] + 1, spec["step"]))
        return list(spec)

    out = {}
    for name, spec in config["experiments"].items():
        spec = spec or {}
        a_exp = grid(spec.get("a_km", config["a_km"]))
        seeds = range(1, spec.get("seeds", config["seeds"]) + 1)
        for value in spec.get("values", ["all"]):
            label = str(value["label"]) if isinstance(value, dict) else str(value)
            a_value = grid(value["a_km"]) if isinstance(value, dict) and "a_km" in value else a_exp
            out[(name, label)] = {(a, s) for a in a_value for s in seeds}
    return out


def count_distinct(config: dict[str, Any], twins: dict[tuple[str, str], tuple[str, str]]) -> int:
    """Distinct simulations: the points of a value and of its twin (the first experiment with the same scene and
    settings) are one set; two points are one run when they share (a_km, seed)."""
    classes: dict[tuple[str, str], set[tuple[int, int]]] = {}
    for key, pts in expected_points(config).items():
        classes.setdefault(twins.get(key, key), set()).update(pts)
    return sum(len(pts) for pts in classes.values())


def test_smoke_twins_are_what_the_config_says() -> None:
    """The hand-made table above rests on these facts of config/smoke.yaml."""
    assert SMOKE["scene"] == {"n_particles": 50, "gravity.r_grav": 10.0, "impacts.omega0_over_omega": 100}
    exps = SMOKE["experiments"]
    assert exps["friction"]["values"][0]["set"] == {"friction.law": "none"}
    assert exps["particles"]["values"][0] == {
        "label": "50",
        "set": {"n_particles": 50, "gravity.r_grav": 10.0},
        "q_H": 5.0,
    }
    assert exps["snapshots"]["set"] == exps["particles"]["values"][1]["set"]
    assert exps["density"]["values"][0]["set"] == {} and exps["sizes"]["values"][0]["set"] == {}


def test_standard_valued_points_map_to_the_standard_run(smoke: survey.Survey) -> None:
    for (name, label), (twin, _) in SMOKE_TWINS.items():
        if twin != "standard":
            continue
        value = next(v for v in smoke.experiments[name].values if v.label == label)
        for a_km in (140000, 170000):
            for seed in (1, 2):
                run = smoke.source(name, value, a_km, seed)
                assert run.run_id == f"standard/a_km~{a_km}/seed~{seed:02d}", (name, label)
    point = "friction/k_f~0/a_km~140000/seed~02"
    assert smoke.sources[point] == "standard/a_km~140000/seed~02"
    assert point not in smoke.runs
    # a value that differs from the standard has its own run
    assert smoke.sources["friction/k_f~0.1/a_km~140000/seed~02"] == "friction/k_f~0.1/a_km~140000/seed~02"
    assert smoke.sources["omega0/omega0_over_omega~200/a_km~140000/seed~01"] in smoke.runs
    # every point has a source, and every source is a run
    n_points = sum(len(list(e.points())) for e in smoke.experiments.values())
    assert len(smoke.sources) == n_points == 113
    assert set(smoke.sources.values()) == set(smoke.runs)


def test_smoke_distinct_runs_equal_an_independent_count(smoke: survey.Survey) -> None:
    # standard 4; omega0 200, dT 0.005, N 80, eps 0.1, k_f 0.1, power law, tau 0.1, rho 450: 4 each;
    # aggregates 1 (3 orbits, not the friction runs), gravity_method 2, snapshots 0 (particles N = 80);
    # 100 steps per impact, paper stepping, rk4_split, constant gravity, mixed precision: 4 each
    assert count_distinct(SMOKE, SMOKE_TWINS) == 4 + 8 * 4 + 1 + 2 + 0 + 5 * 4
    assert len(smoke.runs) == count_distinct(SMOKE, SMOKE_TWINS)


def test_smoke_distinct_runs_are_listed() -> None:
    """The runs the independent count expects, by name: no snapshots run of its own (particles' N = 80 runs
    are the same simulations)."""
    plan = plan_config(copy.deepcopy(SMOKE))
    extra = sorted(r for r in plan.runs if r.startswith("snapshots/"))
    assert extra == [], f"snapshots simulated again although particles/n_particles~80 runs them: {extra}"
    assert plan.sources["snapshots/a_km~170000/seed~01"] == "particles/n_particles~80/a_km~170000/seed~01"


# The same for config/paper.yaml: the paper's standard scene (omega0/Omega = 400, dT = 0.001, N = 500 with
# R_grav = 30 m and q_H = 5, Bridges, k_f = 0, identical sizes, tau = 0.25, rho = 900) is Scene.standard() itself;
# density's 900_0.5 is restitution's 0.5; the snapshots are particles' N = 5000 at seed 1.
PAPER_TWINS: dict[tuple[str, str], tuple[str, str]] = {
    ("omega0", "400"): ("standard", "all"),
    ("gravity_dt", "0.001"): ("standard", "all"),
    ("particles", "500"): ("standard", "all"),
    ("restitution", "bridges"): ("standard", "all"),
    ("friction", "0"): ("standard", "all"),
    ("sizes", "identical"): ("standard", "all"),
    ("optical_depth", "0.25"): ("standard", "all"),
    ("density", "900_bridges"): ("standard", "all"),
    ("density", "900_0.5"): ("restitution", "0.5"),
    ("snapshots", "all"): ("particles", "5000"),
    **KNOB_TWINS,
}
# standard 31 distances x 20 seeds; omega0 5 new values x 23 x 20; gravity_dt 1 x 23 x 20; particles 3 x 23 x 20;
# restitution 2 x 31 x 20; friction 4 x 31 x 20; sizes: power law 36 x 20 + identical at the 5 distances inside the
# standard grid's start (115 000-119 000) x 20; optical_depth 4 x 31 x 20 + tau = 0.25 at 151 000-155 000 x 20;
# density 2 x 39 x 20 (rho = 450); aggregates 9 x 3; gravity_method 4; snapshots 0; the knobs' 8 values other than
# the standard's (10, 25 and 100 steps per impact, paper stepping, rk4_split, rk4, constant gravity, mixed) x 11 x 20
PAPER_RUNS = 620 + 2300 + 460 + 1380 + 1240 + 2480 + (720 + 100) + (2480 + 100) + 1560 + 27 + 4 + 0 + 1760


def test_paper_twins_are_what_the_config_says() -> None:
    paper = read_config("paper")
    exps = paper["experiments"]
    assert paper["scene"] == {} and paper["seeds"] == 20
    assert 400 in exps["omega0"]["values"] and exps["gravity_dt"]["values"] == [0.001, 0.005]
    assert exps["particles"]["values"][0] == {
        "label": "500",
        "set": {"n_particles": 500, "gravity.r_grav": 30.0},
        "q_H": 5.0,
    }
    assert exps["density"]["values"][2]["set"] == exps["restitution"]["values"][1]["set"]
    assert exps["snapshots"]["set"] == exps["particles"]["values"][3]["set"]
    standard = Scene.standard()
    assert (standard.n_particles, standard.gravity.r_grav, standard.gravity.dt_orbits) == (500, 30.0, 0.001)
    assert (standard.impacts.omega0_over_omega, standard.impacts.restitution) == (400, "bridges")
    assert (standard.tau, standard.friction.law, standard.sizes.law) == (0.25, "none", "identical")
    assert count_distinct(paper, PAPER_TWINS) == PAPER_RUNS == 15231


def test_paper_distinct_runs_equal_an_independent_count() -> None:
    plan = plan_config(read_config("paper"))
    twins = [p for p, r in plan.sources.items() if p.startswith("omega0/omega0_over_omega~400/") and p == r]
    assert twins == [], f"{len(twins)} omega0 = 400 points simulated again instead of the standard runs"
    assert len(plan.runs) == PAPER_RUNS


def test_a_value_equal_to_the_standard_in_another_number_type_is_the_standard_run() -> None:
    """omega0/Omega = 100 written as 100.0 in the scene and as 100 in the values is the same simulation."""
    config = copy.deepcopy(SMOKE)
    config["scene"]["impacts.omega0_over_omega"] = 100.0
    plan = plan_config(config)
    assert plan.sources["omega0/omega0_over_omega~100/a_km~140000/seed~01"] == "standard/a_km~140000/seed~01"
    assert len(plan.runs) == len(plan_config(copy.deepcopy(SMOKE)).runs)


def test_quick_and_paper_configs_plan() -> None:
    quick = plan_config(read_config("config"))
    assert quick.label == "quick survey"
    assert len(quick.runs) > 0 and set(quick.sources.values()) == set(quick.runs)
    paper = plan_config(read_config("paper"))
    assert paper.label == "paper survey"
    assert len(paper.experiments["standard"].values[0].a_km) == 31
    assert paper.experiments["standard"].seeds == 20


# --------------------------------------------------------------------------------------------------------------------
# Cost estimates


def test_estimate_grows_with_particles_and_orbits() -> None:
    def scene(n: int, r_grav: float) -> Scene:
        return Scene.standard().with_values({"n_particles": n, "gravity.r_grav": r_grav, "a_km": 130000})

    settings = RunSettings(orbits=10)
    small, large = Run("a", scene(200, 20.0), settings), Run("b", scene(1000, 40.0), settings)
    longer = Run("c", scene(200, 20.0), RunSettings(orbits=100))
    for est in (small.estimate(), large.estimate(), longer.estimate()):
        assert est["seconds"] > 0 and est["runtime_min"] >= 10 and est["mem_mb"] >= 400
    assert large.estimate()["seconds"] > small.estimate()["seconds"]
    assert large.estimate()["mem_mb"] > small.estimate()["mem_mb"]
    assert longer.estimate()["seconds"] == pytest.approx(10 * small.estimate()["seconds"])
    assert longer.estimate()["runtime_min"] > small.estimate()["runtime_min"]
    assert longer.estimate()["mem_mb"] > small.estimate()["mem_mb"]
    assert all(isinstance(v, int) for k, v in small.estimate().items() if k != "seconds")

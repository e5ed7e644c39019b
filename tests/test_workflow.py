"""The Snakemake workflow (workflow/Snakefile): lint, the SLURM profile, the job count of the full survey, refusal
of a bad configuration, rerunning only what a configuration change touches, and the smoke survey end to end to
its report (tables, figures, the accuracy-versus-cost study, the HTML page and how a browser renders it).

Snakemake runs as a subprocess with --directory in a temporary folder, so nothing is written to the repository.
The expensive steps are module-scoped fixtures run once: the smoke survey (config/smoke.yaml, a few minutes on
2 cores), whose gravity_dt runs are made first and reused, and the dry run of config/paper.yaml (~1-3 min of one
core), which runs in the background while the smoke survey does (its test comes last). All are marked `workflow`:
`-m "not workflow"` leaves them out.
"""

from __future__ import annotations

import base64
import copy
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from test_survey import INVALID, PAPER_RUNS

from ringsim.diagnostics import onsets
from ringsim.survey import plan as survey

pytestmark = pytest.mark.workflow

ROOT = Path(__file__).resolve().parents[1]
SNAKEFILE = ROOT / "workflow" / "Snakefile"
SMOKE_YAML = ROOT / "config" / "smoke.yaml"
PAPER_YAML = ROOT / "config" / "paper.yaml"
SCHEMA = ROOT / "config" / "schema.yaml"
SMOKE = yaml.safe_load(SMOKE_YAML.read_text(encoding="utf-8"))
# `ringsim bench` (rule bench) and the scripts' interpreter: this test's environment
ENV = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}"}
TABLES = ["table1", "table2", "table3", "table4"]
FIGURES = [f"fig{k:02d}" for k in range(1, 14)]


def snakemake(
    workdir: Path, *args: str, timeout: float = 600, env: dict[str, str] | None = None
) -> subprocess.CompletedProcess[str]:
    """`snakemake -s workflow/Snakefile --directory workdir ARGS` run in workdir; stdout and stderr captured."""
    cmd = [sys.executable, "-m", "snakemake", "-s", str(SNAKEFILE), "--directory", str(workdir), *args]
    return subprocess.run(
        cmd, cwd=workdir, env=env or ENV, capture_output=True, text=True, timeout=timeout, check=False
    )


def output(proc: subprocess.CompletedProcess[str]) -> str:
    return proc.stdout + proc.stderr


def ok(proc: subprocess.CompletedProcess[str]) -> str:
    text = output(proc)
    assert proc.returncode == 0, f"snakemake exited {proc.returncode}:\n{text[-6000:]}"
    return text


def job_stats(text: str) -> dict[str, int]:
    """The first 'Job stats' table of a snakemake run: rule -> number of jobs."""
    lines = text.splitlines()
    start = lines.index("Job stats:")
    assert lines[start + 1].split() == ["job", "count"], lines[start : start + 3]
    stats = {}
    for line in lines[start + 3 :]:
        parts = line.split()
        if len(parts) != 2:
            break
        stats[parts[0]] = int(parts[1])
    assert "total" in stats and stats["total"] == sum(v for k, v in stats.items() if k != "total"), stats
    return stats


def planned_jobs(text: str) -> list[dict[str, str]]:
    """Every job block of a dry run ('rule NAME:' then indented 'key: value' lines)."""
    jobs: list[dict[str, str]] = []
    current: dict[str, str] | None = None
    for line in text.splitlines():
        head = re.fullmatch(r"(?:local)?rule (\w+):", line.strip()) if not line.startswith("    ") else None
        if head:
            current = {"rule": head.group(1)}
            jobs.append(current)
        elif current is not None and line.startswith("    ") and ": " in line:
            key, value = line.strip().split(": ", 1)
            current[key] = value
        else:
            current = None
    return jobs


def simulated(text: str) -> set[str]:
    """The run ids of the simulate jobs a dry run plans."""
    out = set()
    for job in planned_jobs(text):
        if job["rule"] == "simulate":
            match = re.fullmatch(r"run_id=(\S+)", job["wildcards"])
            assert match, job
            out.add(match.group(1))
    return out


def write_config(path: Path, config: dict[str, Any]) -> Path:
    path.write_text(yaml.safe_dump(config, sort_keys=False), encoding="utf-8")
    return path


# --------------------------------------------------------------------------------------------------------------------
# Static checks and dry runs


def test_lint(tmp_path: Path) -> None:
    text = ok(snakemake(tmp_path, "--configfile", str(SMOKE_YAML), "--lint"))
    assert "Congratulations, your workflow is in a good condition!" in text
    assert not (tmp_path / "results").exists()


def test_slurm_profile_dry_run(tmp_path: Path) -> None:
    """The cluster profile plans the survey with the account and partition of the environment (the cluster's
    defaults without them) and the runs' own time and memory."""
    profile = ROOT / "workflow" / "profiles" / "slurm"
    site = {**ENV, "RINGSIM_SLURM_ACCOUNT": "ringsim", "RINGSIM_SLURM_PARTITION": "compute"}
    args = ("--configfile", str(SMOKE_YAML), "--workflow-profile", str(profile), "-n")
    text = ok(snakemake(tmp_path, *args, env=site))
    assert f"Using workflow specific profile {profile}" in text
    plan = survey.load(SMOKE_YAML, SCHEMA)
    stats = job_stats(text)
    assert stats["simulate"] == len(plan.runs)
    assert stats["gather"] == stats["analyse"] == len(plan.experiments)
    assert (stats["table"], stats["figure"], stats["report"], stats["bench"]) == (4, 13, 1, 1)
    assert (stats["accuracy_cost"], stats["figure_accuracy_cost"]) == (1, 1)
    jobs = planned_jobs(text)
    assert {j["rule"] for j in jobs} >= {
        "simulate",
        "gather",
        "analyse",
        "table",
        "figure",
        "report",
        "bench",
        "accuracy_cost",
        "figure_accuracy_cost",
    }
    for job in jobs:
        if job["rule"] == "simulate":
            run = plan.runs[job["wildcards"].removeprefix("run_id=")]
            est = run.estimate()
            resources = job["resources"]
            assert f"mem_mb={est['mem_mb']}," in resources and f"runtime={est['runtime_min']}," in resources
            assert "slurm_account=ringsim" in resources and "slurm_partition=compute" in resources
            assert "cpus_per_task=1" in resources
        if job["rule"] == "gather":
            assert "mem_mb=8000," in job["resources"] and "runtime=60," in job["resources"]
    bare = {k: v for k, v in ENV.items() if not k.startswith("RINGSIM_SLURM_")}
    for job in planned_jobs(ok(snakemake(tmp_path, *args, env=bare))):
        if job["rule"] == "simulate":
            assert "slurm_account=," in job["resources"] and "slurm_partition=," in job["resources"]
    assert not (tmp_path / "results").exists()


@pytest.mark.parametrize("case", ["seeds_zero", "eq11_value_r_grav"])
def test_invalid_config_refused_by_snakemake(tmp_path: Path, case: str) -> None:
    _, mutate, expected = next(c for c in INVALID if c[0] == case)
    config = copy.deepcopy(SMOKE)
    mutate(config)
    bad = write_config(tmp_path / "bad.yaml", config)
    workdir = tmp_path / "work"
    workdir.mkdir()
    proc = snakemake(workdir, "--configfile", str(bad), "-n")
    assert proc.returncode != 0
    text = output(proc)
    assert "ringsim: invalid survey configuration" in text or "ringsim: config key" in text, text[-3000:]
    for piece in expected:
        assert piece in text, f"{piece!r} not in:\n{text[-3000:]}"
    assert "Traceback" not in text  # a message, not a crash
    assert not (workdir / "results").exists()


def refined_config() -> dict[str, Any]:
    """The smoke survey as a Table 2 survey: Table 2's experiments only, runs that stop at their accretion, and
    distances refined from a coarse grid every 8000 km to 2000 km (2 rounds)."""
    config = copy.deepcopy(SMOKE)
    config["survey"], config["label"] = "table2", "refined smoke survey"
    config["run"].update(stop_when_accreted=True, orbits=4)  # accretion confirmable from 2.5 orbits, checked each
    config["a_km"] = {"coarse": [140000, 148000, 156000, 164000], "resolution": 2000}
    keep = ("standard", "restitution", "friction", "sizes", "optical_depth")
    config["experiments"] = {k: v for k, v in config["experiments"].items() if k in keep}
    config.pop("bench", None)
    return config


def test_table2_survey_dry_run_shows_its_plan(tmp_path: Path) -> None:
    """`snakemake --configfile config/table2.yaml -n` plans the coarse pass of every row and its refinement rounds
    (checkpoints), and no report."""
    text = ok(snakemake(tmp_path, "--configfile", str(ROOT / "config" / "table2.yaml"), "-n"))
    plan = survey.load(ROOT / "config" / "table2.yaml", SCHEMA)
    stats = job_stats(text)
    assert stats["simulate"] == len(plan.runs)
    refined = [(e.name, v) for e in plan.experiments.values() for v in e.refined()]
    assert stats["refine"] == sum(v.refine.rounds for _, v in refined) == 3 * len(refined)
    assert stats["refined"] == len(refined) == 16
    assert "report" not in stats and stats["onsets"] == 5
    assert "checkpoint jobs, which will result in alteration of the DAG" in text
    assert not (tmp_path / "results").exists()


def test_refined_survey_end_to_end(tmp_path: Path) -> None:
    """A refined survey at toy size to its per-run onsets: each round's plan reads the runs so far and adds the
    midpoints of the brackets where an outcome changes; the gathered dataset holds exactly the final plan's
    distances; no bracket wider than the resolution is left where an outcome changes; runs stop at their accretion."""
    import xarray as xr

    from ringsim.survey.refine import Refinement, brackets

    config = write_config(tmp_path / "refined.yaml", refined_config())
    workdir = tmp_path / "work"
    workdir.mkdir()
    ok(snakemake(workdir, "--configfile", str(config), "-c2", "results/onsets/standard.csv", timeout=900))
    plans = [json.loads((workdir / f"results/refine/standard/all/round~{k}.json").read_text()) for k in (1, 2)]
    assert plans[0]["rounds"] == 2 and plans[0]["coarse"] == [140000, 148000, 156000, 164000]
    assert plans[1]["distances"] == sorted({*plans[0]["distances"], *plans[1]["added"]})
    assert sorted(map(int, plans[1]["outcomes"])) == plans[0]["distances"]
    final = plans[1]["distances"]
    refinement = Refinement(tuple(plans[0]["coarse"]), 2000)
    with xr.open_dataset(workdir / "results/datasets/standard.nc") as ds:
        assert [int(a) for a in ds["a_km"].values] == final
        assert int(np.isfinite(ds["accreted_2"].values).sum()) == 2 * len(final)
        accreted = ds["accreted_2"].values[0]
        stopped = ds["stopped_early"].values[0]
        orbits = ds["orbits"].values[0]
    outcomes = {a: (int(row.sum()), 2) for a, row in zip(final, accreted, strict=True)}
    assert brackets(outcomes, refinement) == []
    assert 0 < accreted.sum() < accreted.size  # both outcomes: the refinement had brackets to refine
    assert np.all(accreted[stopped == 1] == 1) and np.all(orbits[stopped == 1] < 4) and stopped.sum() > 0
    assert np.all(orbits[stopped == 0] == 4)
    table = onsets.read_csv(workdir / "results/onsets/standard.csv")
    assert len(table.runs) == 2 * len(final) and table.provenance["survey"] == "refined smoke survey"
    assert {r["a_km"] for r in table.runs} == set(final)


# --------------------------------------------------------------------------------------------------------------------
# The smoke survey for real


@pytest.fixture(scope="module")
def smoke_dir(tmp_path_factory: pytest.TempPathFactory, paper_dry_run: tuple[subprocess.Popen[str], Path]) -> Path:
    """A folder with the runs of one small experiment of the smoke survey (gravity_dt: 4 runs of its own and the
    4 standard runs its dT = 0.001 value shares) and its dataset. (It starts the dry run of the full survey.)"""
    workdir = tmp_path_factory.mktemp("smoke")
    ok(snakemake(workdir, "--configfile", str(SMOKE_YAML), "-c2", "results/datasets/gravity_dt.nc", timeout=900))
    return workdir


def test_a_config_change_reruns_only_the_runs_it_touches(smoke_dir: Path, tmp_path: Path) -> None:
    target = "results/datasets/gravity_dt.nc"
    runs = sorted(p.relative_to(smoke_dir).as_posix() for p in (smoke_dir / "results" / "runs").rglob("*.nc"))
    assert runs == sorted(
        f"results/runs/{prefix}/a_km~{a}/seed~{s:02d}.nc"
        for prefix in ("standard", "gravity_dt/dt_orbits~0.005")
        for a in (140000, 170000)
        for s in (1, 2)
    )
    unchanged = ok(snakemake(smoke_dir, "--configfile", str(SMOKE_YAML), "-n", target))
    assert "Nothing to be done" in unchanged and simulated(unchanged) == set()

    config = copy.deepcopy(SMOKE)
    assert config["experiments"]["gravity_dt"]["values"] == [0.001, 0.005]
    config["experiments"]["gravity_dt"]["values"] = [0.001, 0.004]
    changed = write_config(tmp_path / "changed.yaml", config)
    text = ok(snakemake(smoke_dir, "--configfile", str(changed), "-n", target))
    assert simulated(text) == {
        f"gravity_dt/dt_orbits~0.004/a_km~{a}/seed~{s:02d}" for a in (140000, 170000) for s in (1, 2)
    }
    assert job_stats(text) == {"simulate": 4, "gather": 1, "total": 5}
    assert not (smoke_dir / "results" / "runs" / "gravity_dt" / "dt_orbits~0.004").exists()  # a dry run


def test_a_damaged_run_file_is_set_aside_and_run_again(smoke_dir: Path, tmp_path: Path) -> None:
    """A truncated run file (a disk or a copy that failed) would stop its gather with an HDF error on every rerun:
    the workflow moves it to results/damaged/runs, says so, and plans that run alone again with the gather it
    failed. (On a copy of the smoke folder; a dataset gathered while the file was whole stays valid and is kept.)"""
    workdir = tmp_path / "copy"
    shutil.copytree(smoke_dir, workdir, symlinks=True)
    run_id = "gravity_dt/dt_orbits~0.005/a_km~140000/seed~02"
    damaged = workdir / "results" / "runs" / f"{run_id}.nc"
    damaged.write_bytes(damaged.read_bytes()[:4096])
    (workdir / "results" / "datasets" / "gravity_dt.nc").unlink()  # the gather that met the damaged file failed
    proc = snakemake(workdir, "--configfile", str(SMOKE_YAML), "-n", "results/datasets/gravity_dt.nc")
    text = ok(proc)
    assert f"run file results/runs/{run_id}.nc is damaged (truncated: 4096 of its" in proc.stderr
    assert simulated(text) == {run_id} and job_stats(text) == {"simulate": 1, "gather": 1, "total": 2}
    assert not damaged.exists() and (workdir / "results" / "damaged" / "runs" / f"{run_id}.nc").exists()


@pytest.fixture(scope="module")
def smoke_results(smoke_dir: Path) -> Path:
    """The whole smoke survey to results/report.html (reusing the gravity_dt runs of `smoke_dir`)."""
    ok(snakemake(smoke_dir, "--configfile", str(SMOKE_YAML), "-c2", timeout=1800))
    return smoke_dir / "results"


def read_csv(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    with path.open(newline="", encoding="utf-8") as f:
        reader = csv.DictReader(f)
        return list(reader.fieldnames or []), list(reader)


def value_labels(name: str) -> list[str]:
    return [v["label"] if isinstance(v, dict) else survey.label_of(v) for v in SMOKE["experiments"][name]["values"]]


def test_smoke_outputs_exist(smoke_results: Path) -> None:
    plan = survey.load(SMOKE_YAML, SCHEMA)
    runs = sorted(p.relative_to(smoke_results.parent).as_posix() for p in (smoke_results / "runs").rglob("*.nc"))
    assert runs == sorted(run.path for run in plan.runs.values())
    assert not list((smoke_results / "runs").rglob("*.checkpoint.npz"))  # removed when a run is written
    for kind in ("datasets", "analysis"):
        assert sorted(p.stem for p in (smoke_results / kind).glob("*.nc")) == sorted(plan.experiments)
    assert (smoke_results / "bench" / "effects.json").stat().st_size > 0
    accuracy = json.loads((smoke_results / "bench" / "accuracy_cost.json").read_text(encoding="utf-8"))
    assert accuracy["study"] == "accuracy" and accuracy["size"] == SMOKE["bench"]["accuracy"]["size"]
    assert accuracy["survey_estimate"]["runs"] == PAPER_RUNS  # the paper survey's core-hours, from config/paper.yaml
    assert (smoke_results / "report.html").stat().st_size > 0
    # the movie: one frame per snapshot of the aggregates run it names, the run chosen as movie.py says
    from PIL import Image

    about = json.loads((smoke_results / "figures" / "movie.json").read_text(encoding="utf-8"))
    assert about["run"] in plan.run_files("aggregates")
    with Image.open(smoke_results / "figures" / "movie.gif") as gif:
        assert gif.n_frames == about["frames"] == len(about["times"]) >= 2


DISTANCE_COLUMNS = [
    "survey",
    "experiment",
    "parameter",
    "value",
    "begins_km_ours",
    "begins_lo_km_ours",
    "begins_hi_km_ours",
    "begins_km_paper",
    "continuous_km_ours",
    "continuous_lo_km_ours",
    "continuous_hi_km_ours",
    "continuous_km_paper",
    "n_runs",
    "cpu_hours",
]
STEADY_COLUMNS = [
    "survey",
    "experiment",
    "parameter",
    "value",
    "a_km",
    "n_seeds",
    "c_total_cm_s",
    "c_local_cm_s",
    "c_local_over_v_esc",
    "toomre_q",
    "L_over_lambda_cr_ours",
    "L_over_lambda_cr_paper",
    "impacts_per_orbit",
]
SIZE_COLUMNS = [
    "survey",
    "kind",
    "row",
    "a_km",
    "n_seeds",
    "c_total_cm_s",
    "c_local_cm_s",
    "v_imp_cm_s",
    "v_esc_cm_s",
    "impacts_per_orbit",
]


def _as_float(text: str) -> float:
    return float(text) if text.strip() else math.nan


def test_smoke_tables(smoke_results: Path) -> None:
    import xarray as xr

    expected = {
        "table1": ["omega0", "gravity_dt", "particles"],
        "table2": ["restitution", "friction", "sizes", "optical_depth"],
        "table3": ["restitution", "friction", "optical_depth"],
    }
    for table, experiments in expected.items():
        columns, rows = read_csv(smoke_results / "tables" / f"{table}.csv")
        needed = STEADY_COLUMNS if table == "table3" else DISTANCE_COLUMNS
        assert set(needed) <= set(columns), f"{table}: missing {sorted(set(needed) - set(columns))}"
        assert [(r["experiment"], r["value"]) for r in rows] == [(e, v) for e in experiments for v in value_labels(e)]
        assert {r["survey"] for r in rows} == {"smoke survey"}
        for row in rows:
            with xr.open_dataset(smoke_results / "analysis" / f"{row['experiment']}.nc") as ds:
                point = ds.sel(value=row["value"])
                if table == "table3":
                    assert int(row["a_km"]) == SMOKE["steady_state"]["a_km"]
                    at = point.sel(a_km=int(row["a_km"]))
                    assert _as_float(row["toomre_q"]) == pytest.approx(float(at["toomre_q"]), rel=1e-5)
                    assert _as_float(row["L_over_lambda_cr_ours"]) == pytest.approx(
                        float(at["L_over_lambda_cr"]), rel=1e-5
                    )
                    continue
                for key in ("begins", "continuous"):
                    ours, theirs = _as_float(row[f"{key}_km_ours"]), float(point[f"{key}_km"])
                    assert (math.isnan(ours) and math.isnan(theirs)) or ours == theirs, (table, row["value"], key)
    _, rows1 = read_csv(smoke_results / "tables" / "table1.csv")
    paper = {(r["experiment"], r["value"]): r for r in read_csv(ROOT / "reports" / "reference" / "table1.csv")[1]}
    row = next(r for r in rows1 if (r["experiment"], r["value"]) == ("omega0", "100"))
    assert int(row["begins_km_paper"]) == int(paper[("omega0", "100")]["begins_km"]) == 139000
    columns, rows4 = read_csv(smoke_results / "tables" / "table4.csv")
    assert set(SIZE_COLUMNS) <= set(columns), sorted(set(SIZE_COLUMNS) - set(columns))
    assert [r["kind"] for r in rows4] == ["size bin"] * 3 + ["pair"] * 3
    assert {r["survey"] for r in rows4} == {"smoke survey"}
    assert sum(_as_float(r["n_particles"]) for r in rows4[:3]) == pytest.approx(50.0)  # N = 50 in 3 size bins
    for table in TABLES:
        fragment = (smoke_results / "tables" / f"{table}.html").read_text(encoding="utf-8")
        assert fragment.count("<table") == 1 and "smoke survey" in fragment, table


def test_smoke_figures_are_not_blank(smoke_results: Path) -> None:
    from matplotlib.image import imread

    for figure in [*FIGURES, "accuracy_cost"]:
        png = smoke_results / "figures" / f"{figure}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", figure
        pixels = imread(png)[..., :3]
        assert min(pixels.shape[:2]) >= 300, (figure, pixels.shape)
        assert float(np.var(pixels)) > 2e-3, f"{figure} is blank (pixel variance {np.var(pixels):.2g})"
        assert float(np.mean(pixels < 0.5)) > 0.002, f"{figure} has almost no dark pixels"


def test_smoke_report_holds_every_table_and_figure(smoke_results: Path) -> None:
    page = (smoke_results / "report.html").read_text(encoding="utf-8")
    # Figs. 1-13, accuracy against cost, the fraction of seeds that accrete
    assert len(re.findall(r'<img\b[^>]*\bsrc="data:image/png;base64,', page)) == 15
    gif = base64.b64encode((smoke_results / "figures" / "movie.gif").read_bytes()).decode("ascii")
    assert 'id="movie"' in page and f'src="data:image/gif;base64,{gif}"' in page
    for figure in [*FIGURES, "accuracy_cost"]:
        data = base64.b64encode((smoke_results / "figures" / f"{figure}.png").read_bytes()).decode("ascii")
        assert f'src="data:image/png;base64,{data}"' in page, f"{figure} is not the embedded image"
        assert f'id="{figure}"' in page
    for table in TABLES:
        fragment = (smoke_results / "tables" / f"{table}.html").read_text(encoding="utf-8")
        assert fragment in page, f"{table} is not in the report"
        assert f'id="{table}"' in page
    assert page.count("<table") >= 4
    # Table 2 at the paper's fidelity: the committed summary's standard row beside the paper's and this survey's
    fidelity = page[page.index('id="table2_fidelity"') : page.index('<section id="figures">')]
    data = base64.b64encode((smoke_results / "figures" / "onset_fraction.png").read_bytes()).decode("ascii")
    assert f'src="data:image/png;base64,{data}"' in fidelity
    committed = onsets.read_csv(ROOT / "reports" / "table2" / "standard.csv")
    assert f'<td class="num">{len(committed.runs)}<br>' in fidelity
    assert "137,000" in fidelity and "146,000" in fidelity and "<th>smoke survey</th>" in fidelity
    assert committed.provenance["cpu"] in fidelity
    smoke_onsets = onsets.read_csv(smoke_results / "onsets" / "standard.csv")
    assert len(smoke_onsets.runs) == len(SMOKE["a_km"]) * SMOKE["seeds"]
    # The accuracy-versus-cost section: the study's table (a row per knob value, the paper survey's core-hours) and
    # the accretion outcome of the survey's own knob experiments (a row per value of each, in the study's order)
    assert 'id="accuracy"' in page and "Accuracy versus cost" in page
    section = page[page.index('<section id="accuracy">') : page.index('<section id="provenance">')]
    assert section.count("<table") == 2 and "rk4_split" in section and "core-hours" in section
    assert "<th>ε<sub>n</sub> error</th><th>ε<sub>n</sub> change</th>" in section
    accretion = section[section.index('id="accuracy_accretion"') :]
    knobs = ("omega0", "steps_per_impact", "gravity_dt", "particles", "gravity_expansion", "stepping")
    knobs += ("gravity_precision", "integrator")
    values = sum(len(SMOKE["experiments"][e]["values"]) for e in knobs)
    assert accretion.count("<tr>") == values + 1 and accretion.count("most accurate)</small>") == len(knobs)
    for most_accurate, default in (("paper", "fast"), ("rk4_split", "rk4_onset"), ("100", "50")):
        assert f"{most_accurate} <small>(most accurate)</small>" in accretion
        assert f"{default} <small>(default)</small>" in accretion
    assert "linear <small>(default, most accurate)</small>" in accretion
    steady = SMOKE["steady_state"]["a_km"]  # a distance every knob experiment ran: each row compares c_total
    assert f"<th>c<sub>total</sub> at {steady:,} km</th><th>Welch p</th>" in accretion
    assert len(re.findall(r'<td class="num">[+−][0-9.]+ % ± [0-9.]+ %</td>', accretion)) == values - len(knobs)
    assert "Not here" not in accretion
    assert "smoke survey" in page and "toy size for testing the workflow" in page
    visible = re.sub(r"<!--.*?-->", "", page, flags=re.S)
    assert not re.search(r"\$(title|heading|subtitle|banner|contents|body|footer)\b", visible)  # all filled in
    assert not re.search(r'src="(?!data:)', page)  # self-contained: no external images or scripts


def test_accretion_outcome_names_the_knobs_a_configuration_leaves_out(smoke_results: Path) -> None:
    """A configuration without some knob experiments (or without a knob's most accurate value) gets rows for the
    others and a note naming the rest, in the accuracy table's order."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("report_script", ROOT / "workflow" / "scripts" / "report.py")
    assert spec is not None and spec.loader is not None
    report = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(report)
    analysis = smoke_results / "analysis"
    config = json.dumps({"scene": SMOKE["scene"]})
    section = report.accretion_outcome_section(
        [str(analysis / f"{name}.nc") for name in ("stepping", "omega0", "standard")], config, "smoke survey", True
    )
    assert section.count("<tr>") == 1 + 2 + 2 and section.index("ω<sub>0</sub>/Ω") < section.index("stepping scheme")
    assert (
        "Not here: RK4 steps per impact, ΔT [orbits], N, gravity expansion, gravity precision, contact integrator"
        in section
    )
    assert "paper <small>(most accurate)</small>" in section and "fast <small>(default)</small>" in section
    assert report.accretion_outcome_section([str(analysis / "standard.nc")], config, "smoke survey", True) == ""
    # values without the knob's most accurate one, or numbers labelled in words, are not compared
    assert report._most_accurate("paper", ["fast", "fast_wide"]) is None
    assert report._most_accurate(max, ["100", "200"]) == "200" and report._most_accurate(max, ["soft", "200"]) is None


def test_the_paper_comparison_of_a_survey_that_finds_no_distance(tmp_path: Path) -> None:
    """A Table 1/2 whose rows find no accretion distance (a tiny survey) says so instead of failing the report."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("report_script", ROOT / "workflow" / "scripts" / "report.py")
    assert spec is not None and spec.loader is not None
    report = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(report)
    table = tmp_path / "table2.csv"
    table.write_text("begins_km_paper,begins_km_diff,continuous_km_diff\n137000,,\n", encoding="utf-8")
    data = report.comparison("table2", table)
    assert data["compared"] == 1 and data["kinds"] == [("accretion begins", None), ("continuous accretion", None)]
    note = report.templates([], "items.html").get_template("items.html").module.comparison(data)
    assert "accretion begins: not found within this survey's grid in any of them" in str(note)


def test_smoke_report_renders_in_a_browser(smoke_results: Path, tmp_path: Path) -> None:
    from matplotlib.image import imread

    browser = next((shutil.which(n) for n in ("chromium", "chromium-browser") if shutil.which(n)), None)
    if browser is None:
        pytest.skip("headless Chromium (`chromium` on PATH) is not installed: .ci/run installs it")
    shot = tmp_path / "report.png"
    proc = subprocess.run(
        [
            browser,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            f"--user-data-dir={tmp_path}/p",
            "--window-size=1280,2400",
            f"--screenshot={shot}",
            (smoke_results / "report.html").as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=180,
        check=False,
    )
    assert proc.returncode == 0 and shot.exists(), proc.stderr[-3000:]
    pixels = imread(shot)[..., :3]
    assert pixels.shape[:2] == (2400, 1280)
    assert float(np.var(pixels)) > 1e-3, "the rendered report is blank"
    assert float(np.mean(pixels < 0.5)) > 0.005, "the rendered report shows almost no text"


@pytest.mark.parametrize("width", [1280, 1024])
def test_smoke_report_fits_a_browser_window(smoke_results: Path, tmp_path: Path, width: int) -> None:
    """At the window width, every figure loaded, the page does not scroll sideways and every table fits its box,
    so no column hides behind a scroll bar (tests/report_layout.js measures the rendered page)."""
    import html as html_module

    browser = next((shutil.which(n) for n in ("chromium", "chromium-browser") if shutil.which(n)), None)
    if browser is None:
        pytest.skip("headless Chromium (`chromium` on PATH) is not installed: .ci/run installs it")
    page = (smoke_results / "report.html").read_text(encoding="utf-8")
    script = (ROOT / "tests" / "report_layout.js").read_text(encoding="utf-8")
    probe = tmp_path / "report.html"
    probe.write_text(page.replace("</body>", f"<script>{script}</script></body>"), encoding="utf-8")
    proc = subprocess.run(
        [browser, "--headless", "--no-sandbox", "--disable-gpu", f"--user-data-dir={tmp_path}/p"]
        + [f"--window-size={width},900", "--virtual-time-budget=10000", "--dump-dom", probe.as_uri()],
        capture_output=True,
        text=True,
        timeout=180,
        check=False,
    )
    found = re.findall(r'<pre id="ringsim-layout">(.*?)</pre>', proc.stdout, re.S)
    assert proc.returncode == 0 and found, proc.stderr[-3000:]
    layout = json.loads(html_module.unescape(found[-1]))
    assert len(layout["images"]) >= len(FIGURES) and all(i["loaded"] for i in layout["images"]), layout["images"]
    assert layout["pageWidth"] <= layout["viewport"], f"the page scrolls sideways: {layout}"
    tables = layout["tables"]
    assert len(tables) >= len(TABLES)
    wider = [t for t in tables if t["tableRight"] > t["boxRight"] + 1 or t["boxRight"] > layout["viewport"]]
    assert not wider, f"tables wider than their box at {width} px: {wider}"


# --------------------------------------------------------------------------------------------------------------------
# The full survey's plan


@pytest.fixture(scope="module")
def paper_dry_run(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[subprocess.Popen[str], Path]]:
    """`snakemake -n` of config/paper.yaml (~15 000 jobs, 1-3 min of one core), started in the background: the smoke
    survey below requests it first, so the dry run uses the core its serial steps leave idle."""
    workdir = tmp_path_factory.mktemp("paper")
    cmd = [sys.executable, "-m", "snakemake", "-s", str(SNAKEFILE), "--directory", str(workdir)]
    cmd += ["--configfile", str(PAPER_YAML), "-n", "--quiet", "rules"]
    log_path = workdir / "dry_run.txt"
    with log_path.open("w", encoding="utf-8") as log:
        proc = subprocess.Popen(cmd, cwd=workdir, env=ENV, stdout=log, stderr=subprocess.STDOUT, text=True)
    yield proc, log_path
    if proc.poll() is None:
        proc.kill()
        proc.wait()


def test_paper_dry_run_job_count(paper_dry_run: tuple[subprocess.Popen[str], Path]) -> None:
    """Every distinct simulation of the full survey once: the count reasoned from the configuration by hand
    (tests/test_survey.py PAPER_RUNS: values x distances x seeds less the points that repeat a standard or
    earlier experiment's run), and one gather and analysis per experiment."""
    proc, log_path = paper_dry_run
    returncode = proc.wait(timeout=900)
    text = log_path.read_text(encoding="utf-8")
    assert returncode == 0, text[-6000:]
    stats = job_stats(text)
    assert stats["simulate"] == PAPER_RUNS
    assert stats["gather"] == stats["analyse"] == 12 + 5  # the paper's 12 experiments and the 5 knob experiments
    assert (stats["table"], stats["figure"], stats["report"], stats["bench"], stats["all"]) == (4, 13, 1, 1, 1)
    assert (stats["accuracy_cost"], stats["figure_accuracy_cost"]) == (1, 1)

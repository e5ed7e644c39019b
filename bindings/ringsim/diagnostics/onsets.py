"""Per-run accretion onsets: the small table a survey keeps of each run (whether it accreted by method 1, T_acc,
N_acc, how long it ran, its cost), and what follows from it without the run files: the accretion distances with
bootstrap intervals, and the fraction of seeds that accrete per distance with Wilson intervals.

A Table 2 survey at paper fidelity (config/table2.yaml) is summarised this way under reports/table2/, so the
report of any survey can show it beside the paper's values and its own.
"""

from __future__ import annotations

import csv
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ringsim.diagnostics.analysis import accretion_distances, bootstrap_distances, wilson_interval
from ringsim.run.files import check_version, open_run

COLUMNS = (
    "experiment",
    "value",
    "a_km",
    "seed",
    "accreted",
    "T_acc",
    "N_acc",
    "orbits",
    "stopped_early",
    "wall_seconds",
)
# What each column holds (units): written into the CSV's header lines.
COLUMN_DOCS = {
    "accreted": "1 if a clump kept its members >= 2 orbits after the discarded start (method 1), else 0",
    "T_acc": "orbital periods until the first aggregate (inf: none)",
    "N_acc": "impacts per particle before the first aggregate, both particles of a pair counting (inf: none)",
    "orbits": "orbital periods simulated",
    "stopped_early": "1 if the run ended at its confirmed accretion (stop_when_accreted)",
    "wall_seconds": "wall time of the run, s (one core)",
}
PROVENANCE = ("survey", "status", "ringsim_version", "git_commit", "cpu", "written")


@dataclass
class OnsetTable:
    runs: list[dict[str, Any]]
    provenance: dict[str, str] = field(default_factory=dict)

    @property
    def core_hours(self) -> float:
        return sum(float(r["wall_seconds"]) for r in self.runs) / 3600.0

    def values(self) -> list[tuple[str, str]]:
        """(experiment, value) pairs in the order they appear."""
        return list(dict.fromkeys((str(r["experiment"]), str(r["value"])) for r in self.runs))

    def select(self, experiment: str, value: str) -> list[dict[str, Any]]:
        return [r for r in self.runs if r["experiment"] == experiment and str(r["value"]) == value]


def from_dataset(ds: Any) -> OnsetTable:
    """The runs of a gathered experiment (ringsim.diagnostics.analysis.gather) with their onset results."""
    experiment = str(ds.attrs["experiment"])
    runs = []
    for label in [str(v) for v in ds["value"].values]:
        for a_km in ds["a_km"].values:
            for seed in ds["seed"].values:
                point = ds.sel(value=label, a_km=a_km, seed=seed)
                accreted = float(point["accreted_2"].values)
                if not math.isfinite(accreted):
                    continue  # not a point of this value
                runs.append(
                    {
                        "experiment": experiment,
                        "value": label,
                        "a_km": int(a_km),
                        "seed": int(seed),
                        "accreted": int(accreted > 0.5),
                        "T_acc": float(point["T_acc"].values),
                        "N_acc": float(point["N_acc"].values),
                        "orbits": float(point["orbits"].values),
                        "stopped_early": int(float(point["stopped_early"].values) > 0.5),
                        "wall_seconds": float(point["wall_seconds"].values),
                    }
                )
    provenance = {key: str(ds.attrs.get(key, "")) for key in PROVENANCE if key in ds.attrs}
    provenance["status"] = "complete: every run of the experiment's plan"
    provenance["written"] = _now()
    return OnsetTable(runs, provenance)


def from_runs(paths: Sequence[str | Path], experiment: str, value: str, survey: str, status: str) -> OnsetTable:
    """The onsets of run files themselves (a survey still running: what has finished so far), as one value of one
    experiment; `status` says how complete they are."""

    runs, provenance = [], {"survey": survey, "status": status}
    for path in sorted(str(p) for p in paths):
        with open_run(path) as ds:
            check_version(ds, path)
            times = ds["time"].values
            runs.append(
                {
                    "experiment": experiment,
                    "value": value,
                    "a_km": int(round(float(ds.attrs["scene_a_km"]))),
                    "seed": int(ds.attrs["scene_seed"]),
                    "accreted": int(float(ds["accreted_2"].values) > 0.5),
                    "T_acc": float(ds["T_acc"].values),
                    "N_acc": float(ds["N_acc"].values),
                    "orbits": float(times[-1]),
                    "stopped_early": int(ds.attrs.get("stopped_early", 0)),
                    "wall_seconds": float(ds.attrs["wall_seconds"]),
                }
            )
            for key in ("ringsim_version", "git_commit", "cpu"):
                provenance.setdefault(key, str(ds.attrs.get(key, "")))
    runs.sort(key=lambda r: (r["a_km"], r["seed"]))
    provenance["written"] = _now()
    return OnsetTable(runs, provenance)


def _now() -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())


def write_csv(table: OnsetTable, path: str | Path) -> None:
    """The runs as CSV, after '#' lines with the provenance and the columns' meanings."""
    tmp = Path(path).with_suffix(".tmp")
    with open(tmp, "w", encoding="utf-8", newline="") as f:
        for key in PROVENANCE:
            if key in table.provenance:
                f.write(f"# {key}: {table.provenance[key]}\n")
        for key, doc in COLUMN_DOCS.items():
            f.write(f"# {key}: {doc}\n")
        writer = csv.DictWriter(f, fieldnames=COLUMNS, lineterminator="\n")
        writer.writeheader()
        for row in table.runs:
            writer.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()})
    tmp.replace(path)


def read_csv(path: str | Path) -> OnsetTable:
    """An onset table written by :func:`write_csv`; ValueError naming the file and the line of a bad row."""
    provenance: dict[str, str] = {}
    lines = []
    with open(path, encoding="utf-8") as f:
        for line in f:
            if line.startswith("#"):
                key, _, value = line[1:].strip().partition(": ")
                if key in PROVENANCE:
                    provenance[key] = value
            elif line.strip():
                lines.append(line)
    reader = csv.DictReader(lines)
    if tuple(reader.fieldnames or ()) != COLUMNS:
        raise ValueError(f"{path}: columns {reader.fieldnames} are not those of an onset table {list(COLUMNS)}")
    runs = []
    for number, row in enumerate(reader, start=2):
        try:
            runs.append(
                {
                    "experiment": row["experiment"],
                    "value": row["value"],
                    "a_km": int(row["a_km"]),
                    "seed": int(row["seed"]),
                    "accreted": int(row["accreted"]),
                    "T_acc": float(row["T_acc"]),
                    "N_acc": float(row["N_acc"]),
                    "orbits": float(row["orbits"]),
                    "stopped_early": int(row["stopped_early"]),
                    "wall_seconds": float(row["wall_seconds"]),
                }
            )
        except (TypeError, ValueError) as err:
            raise ValueError(f"{path}: data row {number - 1} is not a valid onset row ({err})") from err
    return OnsetTable(runs, provenance)


def grid(runs: Sequence[dict[str, Any]]) -> tuple[list[int], np.ndarray]:
    """(distances, accreted (A, S) with NaN where a seed was not run) of one value's runs."""
    a_km = sorted({int(r["a_km"]) for r in runs})
    seeds = sorted({int(r["seed"]) for r in runs})
    acc = np.full((len(a_km), len(seeds)), math.nan)
    for r in runs:
        acc[a_km.index(int(r["a_km"])), seeds.index(int(r["seed"]))] = float(r["accreted"])
    return a_km, acc


def distances(runs: Sequence[dict[str, Any]], samples: int, confidence: float, seed: int) -> dict[str, float]:
    """Accretion begins / continuous of one value's runs with bootstrap intervals (analysis.bootstrap_distances)."""
    a_km, acc = grid(runs)
    if not a_km:
        return {"begins": math.nan, "continuous": math.nan}
    out = bootstrap_distances(a_km, acc, samples, confidence, seed)
    out["begins"], out["continuous"] = accretion_distances(a_km, acc)
    return out


def fractions(runs: Sequence[dict[str, Any]], confidence: float) -> list[dict[str, float]]:
    """Per distance: seeds run, seeds accreting, the fraction and its Wilson interval."""
    out = []
    for a in sorted({int(r["a_km"]) for r in runs}):
        at = [r for r in runs if int(r["a_km"]) == a]
        k, n = sum(int(r["accreted"]) for r in at), len(at)
        lo, hi = wilson_interval(k, n, confidence)
        out.append({"a_km": a, "seeds": n, "accreting": k, "fraction": k / n, "lo": lo, "hi": hi})
    return out


def fixed_grid_core_hours(
    runs: Sequence[dict[str, Any]],
    grid: Sequence[int],
    seeds: int,
    orbits: float,
    accreting_run_seconds: float = math.nan,
) -> float:
    """An estimate of what the same row costs on a fixed grid of full-length runs: each grid distance costs `seeds`
    runs at the mean cost of the measured runs at the nearest distance run. A run that stopped at its accretion
    costs `accreting_run_seconds` (a full-length accreting run, measured) where given; else its wall × orbits / the
    orbits it ran, which errs low: an aggregated layer's orbits cost several times an early one's."""
    by_a: dict[int, list[float]] = {}
    for r in runs:
        full = float(r["wall_seconds"]) * orbits / float(r["orbits"])
        if r["stopped_early"] and math.isfinite(accreting_run_seconds):
            full = accreting_run_seconds
        by_a.setdefault(int(r["a_km"]), []).append(full)
    measured = sorted(by_a)
    if not measured:
        return math.nan
    total = 0.0
    for a in grid:
        nearest = min(measured, key=lambda m: (abs(m - a), m))
        total += seeds * sum(by_a[nearest]) / len(by_a[nearest])
    return total / 3600.0

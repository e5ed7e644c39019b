"""Tables 1-4 of Karjalainen & Salo (2004) from the survey's analyses, ours beside the paper's published values
(reports/reference/): results/tables/tableN.csv (one row per value or size bin, units in the column names) and
results/tables/tableN.html (one <table> with its caption: a fragment the report embeds).

  table1  accretion distances I, simulation parameters: omega0, gravity_dt, particles (paper Table 1)
  table2  accretion distances II, physical parameters: restitution, friction, sizes, optical_depth (paper Table 2)
  table3  steady state of identical particles at survey.steady_state.a_km: restitution, friction, optical_depth
  table4  steady state of the size distribution (sizes, value power_law) at that distance

Outside Snakemake (a table reads the experiments ringsim.survey.plan.TABLE_EXPERIMENTS gives it):
  python workflow/scripts/tables.py table2 --results results                # -> results/tables/table2.{csv,html}
  python workflow/scripts/tables.py table4 --results /tmp/smokerun/results --out /tmp/tables
"""

import argparse
import json
import math
import os
import sys
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

# Snakemake runs a copy of this file from .snakemake/scripts/: its `snakemake` object knows the real folder
_sm = globals().get("snakemake")
sys.path.insert(0, str(_sm.scriptdir) if _sm is not None else str(Path(__file__).resolve().parent))

from _script import REPO, logged  # noqa: E402
from _text import esc, finite, first_existing, fmt_km, num, read_csv, same_label, sig, templates  # noqa: E402

from ringsim._core import IMPACT_CAPTURE_GAP, G  # noqa: E402
from ringsim.survey.plan import SIZE_DISTRIBUTION_VALUE, TABLE_EXPERIMENTS  # noqa: E402

PAPER_A_KM = 130_000  # km: the distance of the paper's Tables 3 and 4
TITLES = {
    "table1": "Summary of accretion distances I: simulation parameter check",
    "table2": "Summary of accretion distances II: effect of physical parameters",
    "table3": "Steady-state properties of identical-particle simulations",
    "table4": "Steady-state properties of simulations with a size distribution",
}
# How the paper prints each varied parameter (presentation only; an unknown dim is printed as it is)
PARAMETER_HTML = {
    "omega0_over_omega": "ω<sub>0</sub>/Ω",
    "dt_orbits": "ΔT [orbits]",
    "n_particles": "N",
    "eps_n": "ε<sub>n</sub>",
    "k_f": "k<sub>f</sub> (friction)",
    "sizes": "Size distribution",
    "tau": "τ",
}
# Our values compared with a paper row of another label: the paper has no 'identical' row in its size block,
# its standard case (identical particles, ε_n(v_n), no friction, τ = 0.25) is the row every block repeats.
PAPER_ROW = {("sizes", "identical"): ("restitution", "bridges")}


# --------------------------------------------------------------------------------------------------------------------
# Small helpers


def to_cm_s(values: Any, units: str, name: str) -> Any:
    """Speeds in cm s^-1 from a variable in m s-1 (as the datasets store them)."""
    if units in ("m s-1", "m/s"):
        return values * 100.0
    if units in ("cm s-1", "cm/s"):
        return values
    raise ValueError(f"{name}: expected a speed in m s-1, found units {units!r}")


def paper_row(reference: Sequence[Mapping[str, str]], experiment: str, label: str) -> Mapping[str, str] | None:
    """The paper's row for one of our values (matched by experiment and label, or through PAPER_ROW)."""
    exp, lab = PAPER_ROW.get((experiment, label), (experiment, label))
    return next((row for row in reference if row["experiment"] == exp and same_label(lab, row["value"])), None)


def value_html(ds: Any, label: str) -> str:
    """A value label as the paper prints it; details of a size distribution from the dataset's coordinates."""
    dim = ds.attrs.get("dim", "")
    if dim == "eps_n" and label == "bridges":
        return "ε<sub>n</sub>(v<sub>n</sub>), Bridges et al."
    if dim == "k_f" and same_label(label, "0"):
        return "0 (no friction)"
    if dim == "sizes":
        if label == "identical":
            return "identical particles"
        coords = {
            k: str(ds[f"value_sizes_{k}"].sel(value=label).item())
            for k in ("q", "r_min", "r_max")
            if f"value_sizes_{k}" in ds.coords
        }
        if label == "power_law" and all(coords.get(k) for k in ("q", "r_min", "r_max")):
            return f"power law q = {coords['q']}, {coords['r_min']}–{coords['r_max']} m"
    return esc(label)


def experiment_grid(ds: Any) -> tuple[float, float]:
    ran = ds["n_seeds"].fillna(0).sum("value").values > 0
    a = ds["a_km"].values[ran]
    return (float(a.min()), float(a.max())) if a.size else (math.nan, math.nan)


def rests_on(analyses: Mapping[str, Any], extra: str = "") -> tuple[str, dict[str, Any]]:
    """'Rests on N runs (...), S seeds per point, X CPU-hours' from the analyses' attributes."""
    runs = {name: int(ds.attrs.get("n_runs", 0)) for name, ds in analyses.items()}
    hours = sum(float(ds.attrs.get("cpu_hours", 0.0)) for ds in analyses.values())
    seeds = [ds["n_seeds"].values for ds in analyses.values()]
    flat = [int(s) for arr in seeds for s in arr.ravel() if finite(s) and s > 0]
    per = "–" if not flat else f"{min(flat)}" if min(flat) == max(flat) else f"{min(flat)}–{max(flat)}"
    parts = ", ".join(f"{name} {n}" for name, n in runs.items())
    text = f"Rests on {sum(runs.values())} runs ({parts}), {per} seeds per point, {sig(hours)} CPU-hours{extra}."
    return text, {"n_runs": sum(runs.values()), "cpu_hours": hours}


# --------------------------------------------------------------------------------------------------------------------
# Tables 1 and 2: accretion distances


def distance_rows(analyses: Mapping[str, Any], reference: Sequence[Mapping[str, str]]) -> list[dict[str, Any]]:
    rows: list[dict[str, Any]] = []
    for experiment, ds in analyses.items():
        a_min, a_max = experiment_grid(ds)
        for label in [str(v) for v in ds["value"].values]:
            point = ds.sel(value=label)
            seeds = point["n_seeds"].fillna(0).values
            ran = seeds[seeds > 0]
            paper = paper_row(reference, experiment, label)
            row: dict[str, Any] = {
                "experiment": experiment,
                "parameter": ds.attrs.get("dim", ""),
                "value": label,
                "a_km_min": a_min,
                "a_km_max": a_max,
                "n_seeds_min": int(ran.min()) if ran.size else 0,
                "n_seeds_max": int(ran.max()) if ran.size else 0,
                "n_runs": int(seeds.sum()),
                "cpu_hours": float(point["cpu_hours"].fillna(0).sum()),
            }
            for kind in ("begins", "continuous"):
                km = num(point[f"{kind}_km"].item())
                row[f"{kind}_status"] = "found" if finite(km) else "none within the grid"
                row[f"{kind}_km_ours"] = km
                row[f"{kind}_lo_km_ours"] = num(point[f"{kind}_lo_km"].item())
                row[f"{kind}_hi_km_ours"] = num(point[f"{kind}_hi_km"].item())
                row[f"{kind}_undefined_fraction"] = num(point[f"{kind}_undefined"].item())
                at = point.sel(a_km=int(km)) if finite(km) else None
                row[f"{kind}_r_p_ours"] = num(at["r_p"].item()) if at is not None else math.nan
                extreme = num(at["r_p_extreme"].item()) if at is not None and "r_p_extreme" in at else math.nan
                # the extreme mass ratio's r_p only where it differs from identical particles (a size distribution)
                same = finite(extreme) and abs(extreme - row[f"{kind}_r_p_ours"]) < 1e-9
                row[f"{kind}_r_p_extreme_ours"] = math.nan if same else extreme
                row[f"{kind}_km_paper"] = num(paper[f"{kind}_km"]) if paper else math.nan
                row[f"{kind}_r_p_paper"] = num(paper[f"{kind}_r_p"]) if paper else math.nan
                row[f"{kind}_r_p_mu1000_paper"] = num(paper.get(f"{kind}_r_p_mu1000")) if paper else math.nan
                row[f"{kind}_km_diff"] = (
                    km - row[f"{kind}_km_paper"] if finite(km) and finite(row[f"{kind}_km_paper"]) else math.nan
                )
            row["paper_row"] = f"{paper['experiment']} {paper['value']}" if paper else ""
            row["paper_figure"] = paper["figure"] if paper else ""
            row["paper_note"] = paper["note"] if paper else ""
            rows.append(row)
    return rows


def groups(
    analyses: Mapping[str, Any], rows: Sequence[Mapping[str, Any]], note: Callable[[str, Any], str]
) -> list[Any]:
    """The tables' row groups, one per experiment: its parameter as the paper prints it, a note, its rows (each
    with its value's HTML beside the CSV's columns)."""
    out = []
    for experiment, ds in analyses.items():
        dim = ds.attrs.get("dim", "")
        group = [
            {**r, "value_html": value_html(ds, r["value"]), "standard_row": (experiment, r["value"]) in PAPER_ROW}
            for r in rows
            if r["experiment"] == experiment
        ]
        label = PARAMETER_HTML.get(dim, esc(dim or experiment))
        out.append({"label": label, "note": f"experiment {esc(experiment)}{note(experiment, ds)}", "rows": group})
    return out


def distance_context(
    analyses: Mapping[str, Any], reference: Sequence[Mapping[str, str]], rows: Sequence[Mapping[str, Any]]
) -> dict[str, Any]:
    """Tables 1 and 2: the row groups and the paper's rows this survey has no value for."""
    missing = []
    for experiment, ds in analyses.items():
        ours = [str(v) for v in ds["value"].values]
        absent = [
            r["value"]
            for r in reference
            if r["experiment"] == experiment and not any(same_label(o, r["value"]) for o in ours)
        ]
        if absent:
            missing.append(f"{PARAMETER_HTML.get(ds.attrs.get('dim', ''), esc(experiment))} {', '.join(absent)}")

    def note(experiment: str, ds: Any) -> str:
        a_min, a_max = experiment_grid(ds)
        figure = next((r["figure"] for r in reference if r["experiment"] == experiment and r.get("figure")), "")
        where = f"{fmt_km(a_min)}–{fmt_km(a_max)} km" if finite(a_min) else "no runs"
        return f", distances {where}" + (f"; paper: {esc(figure)}" if figure else "")

    return {"groups": groups(analyses, rows, note), "missing": missing, "rests": rests_on(analyses)[0]}


# --------------------------------------------------------------------------------------------------------------------
# Table 3: steady state of identical particles


def nearest_a(ds: Any, a_km: float) -> int:
    a = ds["a_km"].values
    ran = ds["n_seeds"].fillna(0).sum("value").values > 0
    candidates = a[ran] if ran.any() else a
    return int(candidates[abs(candidates - a_km).argmin()])


STEADY = [
    # (CSV column of the mean, of its error, analysis variable, of its error, a speed to give in cm s^-1)
    ("c_total_cm_s", "c_total_sem_cm_s", "c_total", "c_total_sem", True),
    ("c_local_cm_s", "c_local_sem_cm_s", "c_local", "c_local_sem", True),
    ("c_local_over_v_esc", "c_local_over_v_esc_sem", "c_local_over_v_esc", None, False),
    ("toomre_q", "toomre_q_sem", "toomre_q", "toomre_q_sem", False),
    ("L_over_lambda_cr_ours", "L_over_lambda_cr_sem", "L_over_lambda_cr", "L_over_lambda_cr_sem", False),
    ("impacts_per_orbit", "impacts_per_orbit_sem", "impact_rate", "impact_rate_sem", False),
]


def _ratio_sem(point: Any) -> float:
    """The analysis keeps no error of c_local/v_esc: propagated from those of c_local and v_esc."""
    c, c_sem = num(point["c_local"].item()), num(point["c_local_sem"].item())
    v, v_sem = num(point["v_esc"].item()), num(point["v_esc_sem"].item())
    if not (finite(c) and finite(v)) or c == 0 or v == 0:
        return math.nan
    rel = [x for x in (c_sem / c, v_sem / v) if finite(x)]
    return abs(c / v) * math.sqrt(sum(x * x for x in rel)) if rel else math.nan


def steady_rows(
    analyses: Mapping[str, Any], reference: Sequence[Mapping[str, str]], a_km: float
) -> list[dict[str, Any]]:
    rows: list[dict[str, Any]] = []
    for experiment, ds in analyses.items():
        at = nearest_a(ds, a_km)
        for label in [str(v) for v in ds["value"].values]:
            point = ds.sel(value=label, a_km=at)
            seeds = point["n_seeds"].item()
            row: dict[str, Any] = {
                "experiment": experiment,
                "parameter": ds.attrs.get("dim", ""),
                "value": label,
                "a_km": at,
                "n_seeds": int(seeds) if finite(seeds) else 0,
                "cpu_hours": num(point["cpu_hours"].item()),
            }
            for column, sem_column, name, sem_name, speed in STEADY:
                mean = num(point[name].item())
                sem = num(point[sem_name].item()) if sem_name else _ratio_sem(point)
                if speed:
                    units = ds[name].attrs.get("units", "")
                    mean, sem = to_cm_s(mean, units, name), to_cm_s(sem, units, name)
                row[column], row[sem_column] = mean, sem
            paper = paper_row(reference, experiment, label)
            theirs = num(paper["L_over_lambda_cr"]) if paper else math.nan
            ours = row["L_over_lambda_cr_ours"]
            row["L_over_lambda_cr_paper"] = theirs
            row["L_over_lambda_cr_diff"] = ours - theirs if finite(ours) and finite(theirs) else math.nan
            row["paper_a_km"] = PAPER_A_KM if paper else math.nan
            rows.append(row)
    return rows


def steady_context(rows: Sequence[Mapping[str, Any]], analyses: Mapping[str, Any], a_km: float) -> dict[str, Any]:
    """Table 3: the row groups and the distances the rows come from."""
    used = sorted({int(r["a_km"]) for r in rows})
    point_runs = sum(int(r["n_seeds"]) for r in rows)
    point_hours = sum(float(r["cpu_hours"]) for r in rows if finite(r["cpu_hours"]))
    at = ", ".join(f"{a:,} km" for a in used)
    rest, _ = rests_on(analyses, f"; the rows use {point_runs} of these runs ({sig(point_hours)} CPU-hours), at {at}")
    where = ", ".join(f"{a:,}" for a in used)
    return {"groups": groups(analyses, rows, lambda e, ds: ""), "used": used, "where": where, "a_km": a_km} | {
        "rests": rest
    }


# --------------------------------------------------------------------------------------------------------------------
# Table 4: steady state of the size distribution


def bin_names(k: int) -> list[str]:
    if k == 3:
        return ["small", "intermediate", "large"]
    return [f"bin {i + 1}" for i in range(k)]


def _mean_sem(values: Any) -> tuple[float, float, int]:
    import numpy as np

    v = np.asarray(values, dtype=np.float64)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return math.nan, math.nan, 0
    sem = float(np.std(v, ddof=1) / math.sqrt(v.size)) if v.size > 1 else math.nan
    return float(v.mean()), sem, int(v.size)


def sizes_rows(dataset: Any, analysis: Any, a_km: float, value: str = SIZE_DISTRIBUTION_VALUE) -> list[dict[str, Any]]:
    if value not in [str(v) for v in dataset["value"].values]:
        raise ValueError(f"the sizes dataset has no value {value!r} (values: {list(dataset['value'].values)})")
    at = nearest_a(analysis.sel(value=[value]), a_km)
    point = dataset.sel(value=value, a_km=at)
    ran = [s for s in point["seed"].values if finite(point["accreted_2"].sel(seed=s).item())]
    point = point.sel(seed=ran)
    k = point.sizes["size_bin"]
    names = bin_names(k)
    centres = [float(c) for c in point["size_bin"].values]

    def speed(name: str) -> Any:
        return to_cm_s(point[name], point[name].attrs.get("units", ""), name)

    c_total, c_local = speed("c_total_by_size"), speed("c_local_by_size")
    v_imp = speed("impact_relative_speed_by_size")
    rows: list[dict[str, Any]] = []
    for i, name in enumerate(names):
        row: dict[str, Any] = {
            "kind": "size bin",
            "row": name,
            "a_km": at,
            "n_seeds": len(ran),
            "size_bin_centre_m": centres[i],
        }
        for column, sem_column, arr in (
            ("r_mean_m", "r_mean_sem_m", point["radius_by_size"].isel(size_bin=i)),
            ("n_particles", "n_particles_sem", point["n_by_size"].isel(size_bin=i)),
            ("c_total_cm_s", "c_total_sem_cm_s", c_total.isel(size_bin=i)),
            ("c_local_cm_s", "c_local_sem_cm_s", c_local.isel(size_bin=i)),
        ):
            row[column], row[sem_column], _ = _mean_sem(arr.values)
        rows.append(row)
    pairs = [(0, 0), (0, k - 1), (k - 1, k - 1)]
    for i, j in pairs:
        # mutual escape speed of the two bins' mean particles, per seed
        m1, m2 = point["mass_by_size"].isel(size_bin=i), point["mass_by_size"].isel(size_bin=j)
        r1, r2 = point["radius_by_size"].isel(size_bin=i), point["radius_by_size"].isel(size_bin=j)
        v_esc = (2.0 * G * (m1 + m2) / (r1 + r2)) ** 0.5 * 100.0  # cm s^-1
        imp = v_imp.isel(size_bin=i, size_bin_other=j)
        rate = point["impacts_per_orbit_by_size"].isel(size_bin=i, size_bin_other=j)
        contacts = point["contacts_per_orbit_by_size"].isel(size_bin=i, size_bin_other=j)
        row = {"kind": "pair", "row": f"{names[i]}–{names[j]}", "a_km": at, "n_seeds": len(ran)}
        for column, sem_column, values in (
            ("v_imp_cm_s", "v_imp_sem_cm_s", imp.values),
            ("v_esc_cm_s", "v_esc_sem_cm_s", v_esc.values),
            ("v_imp_over_v_esc", "v_imp_over_v_esc_sem", (imp / v_esc).values),
            ("impacts_per_orbit", "impacts_per_orbit_sem", rate.values),
            ("contacts_per_orbit", "contacts_per_orbit_sem", contacts.values),
        ):
            row[column], row[sem_column], _ = _mean_sem(values)
        rows.append(row)
    return rows


def sizes_context(rows: Sequence[Mapping[str, Any]], analysis: Any, dataset: Any) -> dict[str, Any]:
    """Table 4: the size distribution's law and what the rows rest on."""
    at, seeds = rows[0]["a_km"], rows[0]["n_seeds"]
    rest, _ = rests_on({"sizes": analysis}, f"; the rows use the {seeds} power-law runs at {at:,} km")
    coords = {
        k: str(dataset[f"value_sizes_{k}"].sel(value=SIZE_DISTRIBUTION_VALUE).item())
        for k in ("q", "r_min", "r_max")
        if f"value_sizes_{k}" in dataset.coords
    }
    law = (
        f"dN/dr ∝ r<sup>−{coords['q']}</sup> on {coords['r_min']}–{coords['r_max']} m"
        if len(coords) == 3
        else "the power-law size distribution"
    )
    return {"law": law, "rests": rest, "capture_gap": IMPACT_CAPTURE_GAP}


# --------------------------------------------------------------------------------------------------------------------
# The rule


def write_table(
    table: str,
    analysis_paths: Sequence[str],
    dataset_paths: Sequence[str],
    reference_dirs: Sequence[str],
    survey: Mapping[str, Any] | None,
    csv_out: str,
    html_out: str,
    log: str | None,
    template_dirs: Sequence[str] = (),
) -> None:
    import pandas as pd
    import xarray as xr

    if table not in TITLES:
        raise ValueError(f"unknown table {table!r} (tables: {', '.join(TITLES)})")
    with logged(log) as logger:
        analyses: dict[str, Any] = {}
        for path in analysis_paths:
            with xr.open_dataset(path) as ds:
                analyses[ds.attrs.get("experiment", Path(path).stem)] = ds.load()
        if not analyses:
            raise ValueError(f"{table}: no analyses given")
        first = next(iter(analyses.values()))
        info = dict(survey) if survey else json.loads(first.attrs["survey_json"])
        info.setdefault("label", first.attrs.get("survey", ""))
        info.setdefault("reduced", first.attrs.get("reduced", ""))
        steady_a = float(info.get("steady_state", {}).get("a_km", PAPER_A_KM))
        reference_dir = first_existing([*reference_dirs, REPO / "reports" / "reference"], "table1.csv", "paper tables")
        logger.info(
            "%s from %s (%s), the paper's values from %s", table, ", ".join(analyses), info["label"], reference_dir
        )
        context: dict[str, Any]
        if table in ("table1", "table2"):
            reference = read_csv(reference_dir / f"{table}.csv")
            rows = distance_rows(analyses, reference)
            bootstrap = json.loads(first.attrs.get("bootstrap_json", "{}")) or info.get("bootstrap", {})
            context = distance_context(analyses, reference, rows)
            context |= {
                "confidence": float(bootstrap.get("confidence", 0.68)),
                "samples": int(bootstrap.get("samples", 0)),
            }
        elif table == "table3":
            rows = steady_rows(analyses, read_csv(reference_dir / "table3.csv"), steady_a)
            context = steady_context(rows, analyses, steady_a)
        else:
            if len(dataset_paths) != 1 or "sizes" not in analyses:
                raise ValueError("table4 needs the sizes analysis and the sizes dataset")
            with xr.open_dataset(dataset_paths[0]) as ds:
                dataset = ds.load()
            rows = sizes_rows(dataset, analyses["sizes"], steady_a)
            context = sizes_context(rows, analyses["sizes"], dataset)
        html = (
            templates(template_dirs, "tables.html")
            .get_template("tables.html")
            .render(table=table, title=TITLES[table], survey=info, rows=rows, paper_a_km=PAPER_A_KM, **context)
        )
        frame = pd.DataFrame(rows)
        frame.insert(0, "survey", info["label"])
        Path(csv_out).parent.mkdir(parents=True, exist_ok=True)
        frame.to_csv(csv_out, index=False, float_format="%.6g")
        Path(html_out).parent.mkdir(parents=True, exist_ok=True)
        Path(html_out).write_text(html, encoding="utf-8")
        logger.info("wrote %s (%d rows) and %s", csv_out, len(frame), html_out)


def main() -> None:
    sm = _sm
    if sm is not None:
        write_table(
            sm.wildcards.table,
            list(sm.input.analyses),
            list(sm.input.datasets),
            [sm.params.reference_dir],
            json.loads(sm.params.survey),
            sm.output.csv,
            sm.output.html,
            sm.log[0],
            [os.path.dirname(sm.input.templates[0])],
        )
        return
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("table", choices=sorted(TITLES))
    parser.add_argument("--results", default="results", help="the survey's results folder (default: results)")
    parser.add_argument("--out", help="where tableN.csv and tableN.html go (default: RESULTS/tables)")
    parser.add_argument("--reference-dir", default=str(REPO / "reports" / "reference"), help="the paper's values")
    args = parser.parse_args()
    experiments = TABLE_EXPERIMENTS[args.table]
    results = Path(args.results)
    out = Path(args.out) if args.out else results / "tables"
    write_table(
        args.table,
        [str(results / "analysis" / f"{name}.nc") for name in experiments],
        [str(results / "datasets" / f"{name}.nc") for name in experiments] if args.table == "table4" else [],
        [args.reference_dir],
        None,
        str(out / f"{args.table}.csv"),
        str(out / f"{args.table}.html"),
        None,
    )


if __name__ == "__main__":
    main()

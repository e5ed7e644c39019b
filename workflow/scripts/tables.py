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
import sys
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

# Snakemake runs a copy of this file from .snakemake/scripts/: its `snakemake` object knows the real folder
_sm = globals().get("snakemake")
sys.path.insert(0, str(_sm.scriptdir) if _sm is not None else str(Path(__file__).resolve().parent))

from _script import REPO, logged  # noqa: E402
from _text import (  # noqa: E402
    MINUS,
    PAPER_SHORT,
    esc,
    finite,
    first_existing,
    fmt_km,
    fmt_signed_km,
    num,
    pm,
    read_csv,
    same_label,
    sig,
)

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


def seeds_text(lo: Any, hi: Any) -> str:
    if not finite(lo):
        return "–"
    return f"{int(lo)}" if int(lo) == int(hi) else f"{int(lo)}–{int(hi)}"


def survey_caption(survey: Mapping[str, Any]) -> str:
    text = f'<span class="survey">{esc(survey["label"])}</span>'
    if survey.get("reduced"):
        text += f' <span class="reduced">(reduced: {esc(survey["reduced"])})</span>'
    return text


def rests_on(analyses: Mapping[str, Any], extra: str = "") -> tuple[str, dict[str, Any]]:
    """'Rests on N runs (...), S seeds per point, X CPU-hours' from the analyses' attributes."""
    runs = {name: int(ds.attrs.get("n_runs", 0)) for name, ds in analyses.items()}
    hours = sum(float(ds.attrs.get("cpu_hours", 0.0)) for ds in analyses.values())
    seeds = [ds["n_seeds"].values for ds in analyses.values()]
    flat = [float(s) for arr in seeds for s in arr.ravel() if finite(s) and s > 0]
    per = seeds_text(min(flat), max(flat)) if flat else "–"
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


def _interval(lo: float, hi: float, a_max: float) -> str:
    if not finite(lo) and not finite(hi):
        return f"[&gt; {fmt_km(a_max)}]"

    def bound(x: float) -> str:
        return fmt_km(x) if finite(x) else f"&gt; {fmt_km(a_max)}"

    return f"[{bound(lo)}, {bound(hi)}]"


def distance_html(
    table: str,
    rows: Sequence[Mapping[str, Any]],
    analyses: Mapping[str, Any],
    reference: Sequence[Mapping[str, str]],
    survey: Mapping[str, Any],
    bootstrap: Mapping[str, Any],
) -> str:
    rest, _ = rests_on(analyses)
    conf = float(bootstrap.get("confidence", 0.68))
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
    number = table[-1]
    caption = [
        f"<strong>Table {number}.</strong> {TITLES[table]}. {survey_caption(survey)}.",
        "Ours: a run accretes when a clump survives at least 2 orbits after the discarded start (method 1); "
        "<em>accretion begins</em> = the smallest distance where at least one seed accretes, <em>continuous "
        "accretion</em> = the smallest distance from which every seed, there and farther out, accretes; "
        f"in brackets the {conf:.0%} bootstrap interval over seeds ({int(bootstrap.get('samples', 0))} resamples; "
        "&gt; a = the bound lies beyond the outermost distance a of the grid). r<sub>p</sub> for identical "
        "particles (m<sub>1</sub>/m<sub>2</sub> = 1) at that distance.",
        f"Paper: {PAPER_SHORT}, Table {number} (20 seeds of 50 orbits every 1000 km, visual detection).",
    ]
    if missing:
        caption.append("Paper rows not in this survey: " + "; ".join(missing) + ".")
    caption.append(esc(rest))
    out = [f'<table class="ringsim-table distances" id="{table}-data">', f"<caption>{' '.join(caption)}</caption>"]
    out.append(
        '<thead><tr><th rowspan="2">Value</th><th colspan="4">Accretion begins</th>'
        '<th colspan="4">Continuous accretion</th><th rowspan="2">Seeds per distance</th>'
        '<th rowspan="2">Runs</th><th rowspan="2">CPU-hours</th></tr><tr>'
        + "<th>ours [km]</th><th>r<sub>p</sub></th><th>paper [km] (r<sub>p</sub>)</th><th>ours − paper [km]</th>" * 2
        + "</tr></thead>"
    )
    for experiment, ds in analyses.items():
        group = [r for r in rows if r["experiment"] == experiment]
        a_min, a_max = experiment_grid(ds)
        figure = next((r["figure"] for r in reference if r["experiment"] == experiment and r.get("figure")), "")
        label = PARAMETER_HTML.get(ds.attrs.get("dim", ""), esc(ds.attrs.get("dim", experiment)))
        where = f"{fmt_km(a_min)}–{fmt_km(a_max)} km" if finite(a_min) else "no runs"
        note = f"experiment {esc(experiment)}, distances {where}" + (f"; paper: {esc(figure)}" if figure else "")
        out.append(f'<tbody><tr class="group"><th colspan="12">{label} <span class="note">({note})</span></th></tr>')
        for r in group:
            cells = [f'<td class="label">{value_html(ds, r["value"])}</td>']
            for kind in ("begins", "continuous"):
                km = r[f"{kind}_km_ours"]
                interval = _interval(r[f"{kind}_lo_km_ours"], r[f"{kind}_hi_km_ours"], r["a_km_max"])
                found = fmt_km(km) if finite(km) else "<em>none within the grid</em>"
                cells.append(f'<td class="num">{found}<br><small>{interval}</small></td>')
                rp = sig(r[f"{kind}_r_p_ours"]) if finite(km) else ""
                if finite(r[f"{kind}_r_p_extreme_ours"]):
                    rp += f"<br><small>{sig(r[f'{kind}_r_p_extreme_ours'])} extreme mass ratio</small>"
                cells.append(f'<td class="num">{rp}</td>')
                if finite(r[f"{kind}_km_paper"]):
                    paper = f"{fmt_km(r[f'{kind}_km_paper'])} ({r[f'{kind}_r_p_paper']:.3f})"
                    if finite(r[f"{kind}_r_p_mu1000_paper"]):
                        mu = r[f"{kind}_r_p_mu1000_paper"]
                        paper += f"<br><small>({mu:.3f} at m<sub>1</sub>/m<sub>2</sub> = 1000)</small>"
                    if (r["experiment"], r["value"]) in PAPER_ROW:
                        paper += "<br><small>the paper's standard case</small>"
                else:
                    paper = '<span class="na">not in the paper</span>' if kind == "begins" else ""
                cells.append(f'<td class="num">{paper}</td>')
                cells.append(f'<td class="num">{fmt_signed_km(r[f"{kind}_km_diff"])}</td>')
            cells.append(f'<td class="num">{seeds_text(r["n_seeds_min"], r["n_seeds_max"])}</td>')
            cells.append(f'<td class="num">{r["n_runs"]}</td>')
            cells.append(f'<td class="num">{sig(r["cpu_hours"])}</td>')
            out.append("<tr>" + "".join(cells) + "</tr>")
        out.append("</tbody>")
    out.append("</table>")
    return "\n".join(out) + "\n"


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


def steady_html(
    rows: Sequence[Mapping[str, Any]], analyses: Mapping[str, Any], survey: Mapping[str, Any], a_km: float
) -> str:
    used = sorted({int(r["a_km"]) for r in rows})
    point_runs = sum(int(r["n_seeds"]) for r in rows)
    point_hours = sum(float(r["cpu_hours"]) for r in rows if finite(r["cpu_hours"]))
    rest, _ = rests_on(
        analyses,
        f"; the rows use {point_runs} of these runs ({sig(point_hours)} CPU-hours), at "
        + ", ".join(f"{a:,} km" for a in used),
    )
    where = ", ".join(f"{a:,}" for a in used)
    caption = [
        f"<strong>Table 3.</strong> {TITLES['table3']}, at a = {where} km. {survey_caption(survey)}.",
        "Seed means ± standard error over seeds of the quantities after the discarded start: c<sub>total</sub> "
        "the 3-D velocity dispersion, c<sub>local</sub> the local one (10 nearest neighbours), v<sub>esc</sub> the "
        "escape speed of a particle pair (error of the ratio propagated from c<sub>local</sub> and "
        "v<sub>esc</sub>), Q Toomre's parameter (eq. 23, from c<sub>total</sub>), L/λ<sub>cr</sub> the box width "
        "over the critical wavelength, impacts per particle per orbit (one per approach of a pair, as in Table 4).",
        f"Paper: {PAPER_SHORT}, Table 3, at a = {PAPER_A_KM:,} km; our copy of the paper holds out every column but "
        "L/λ<sub>cr</sub>, so only that one is compared.",
    ]
    if any(a != PAPER_A_KM for a in used):
        caption.append(
            f"The survey's steady-state distance is {int(a_km):,} km"
            + (f" (the nearest run: {where} km)" if any(a != a_km for a in used) else "")
            + f"; L/λ<sub>cr</sub> falls as a<sup>−3</sup> at a fixed box, so it is compared at another distance "
            f"than the paper's {PAPER_A_KM:,} km."
        )
    caption.append(esc(rest))
    out = ['<table class="ringsim-table steady" id="table3-data">', f"<caption>{' '.join(caption)}</caption>"]
    out.append(
        '<thead><tr><th rowspan="2">Value</th><th rowspan="2">c<sub>total</sub> [cm s<sup>−1</sup>]</th>'
        '<th rowspan="2">c<sub>local</sub> [cm s<sup>−1</sup>]</th><th rowspan="2">c<sub>local</sub>/'
        'v<sub>esc</sub></th><th rowspan="2">Q</th><th colspan="3">L/λ<sub>cr</sub></th>'
        '<th rowspan="2">Impacts/orbit</th><th rowspan="2">Seeds</th></tr>'
        "<tr><th>ours</th><th>paper</th><th>ours − paper</th></tr></thead>"
    )
    for experiment, ds in analyses.items():
        label = PARAMETER_HTML.get(ds.attrs.get("dim", ""), esc(ds.attrs.get("dim", experiment)))
        out.append(
            f'<tbody><tr class="group"><th colspan="10">{label} <span class="note">(experiment '
            f"{esc(experiment)})</span></th></tr>"
        )
        for r in (r for r in rows if r["experiment"] == experiment):
            diff = r["L_over_lambda_cr_diff"]
            cells = [
                f'<td class="label">{value_html(ds, r["value"])}</td>',
                f'<td class="num">{pm(r["c_total_cm_s"], r["c_total_sem_cm_s"])}</td>',
                f'<td class="num">{pm(r["c_local_cm_s"], r["c_local_sem_cm_s"])}</td>',
                f'<td class="num">{pm(r["c_local_over_v_esc"], r["c_local_over_v_esc_sem"])}</td>',
                f'<td class="num">{pm(r["toomre_q"], r["toomre_q_sem"])}</td>',
                f'<td class="num">{pm(r["L_over_lambda_cr_ours"], r["L_over_lambda_cr_sem"])}</td>',
                '<td class="num">'
                + (
                    f"{r['L_over_lambda_cr_paper']:.2f}"
                    if finite(r["L_over_lambda_cr_paper"])
                    else '<span class="na">not in the paper</span>'
                )
                + "</td>",
                f'<td class="num">{(MINUS if diff < 0 else "+") + f"{abs(diff):.2f}" if finite(diff) else ""}</td>',
                f'<td class="num">{pm(r["impacts_per_orbit"], r["impacts_per_orbit_sem"])}</td>',
                f'<td class="num">{r["n_seeds"]}</td>',
            ]
            out.append("<tr>" + "".join(cells) + "</tr>")
        out.append("</tbody>")
    out.append("</table>")
    return "\n".join(out) + "\n"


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


def sizes_html(rows: Sequence[Mapping[str, Any]], analysis: Any, dataset: Any, survey: Mapping[str, Any]) -> str:
    at = rows[0]["a_km"]
    seeds = rows[0]["n_seeds"]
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
    centres = ", ".join(sig(r["size_bin_centre_m"]) for r in rows if r["kind"] == "size bin")
    caption = [
        f"<strong>Table 4.</strong> {TITLES['table4']} ({law}) at a = {at:,} km. {survey_caption(survey)}.",
        f"Particles in {sum(r['kind'] == 'size bin' for r in rows)} logarithmic size bins (centres {centres} m); "
        "seed means ± standard error over seeds after the discarded start. ⟨r⟩ mean radius and N particles per "
        "bin; c<sub>total</sub> and c<sub>local</sub> velocity dispersions of the bin's particles; v<sub>imp</sub> "
        "rms relative speed |v<sub>1</sub> − v<sub>2</sub>| at the impacts between the two bins (not only its "
        "normal part: the pair's energy, as in the escape criterion); v<sub>esc</sub> = (2G(m<sub>1</sub>+"
        "m<sub>2</sub>)/(r<sub>1</sub>+r<sub>2</sub>))<sup>1/2</sup> of the bins' mean particles; impacts per orbit "
        "per particle of the first bin with particles of the second, an impact being one approach of the pair (a "
        "pair that parts with negative Hill energy and touches again within "
        f"{IMPACT_CAPTURE_GAP:g} of the smaller radius makes no new impact: docs/model.md); contacts per orbit "
        "the same for every contact onset, re-contacts within an impact included.",
        f"Paper: {PAPER_SHORT}, Table 4 (at {PAPER_A_KM:,} km, sizes 0.5–5 m): its values are held out of our copy of "
        "the paper as an independent check of the simulator, so nothing is compared here.",
        esc(rest),
    ]
    out = ['<table class="ringsim-table sizes" id="table4-data">', f"<caption>{' '.join(caption)}</caption>"]
    out.append(
        "<thead><tr><th>Size bin</th><th>⟨r⟩ [m]</th><th>N</th><th>c<sub>total</sub> [cm s<sup>−1</sup>]</th>"
        "<th>c<sub>local</sub> [cm s<sup>−1</sup>]</th><th></th></tr></thead><tbody>"
    )
    for r in (r for r in rows if r["kind"] == "size bin"):
        out.append(
            f'<tr><td class="label">{esc(r["row"].capitalize())}</td><td class="num">'
            f'{pm(r["r_mean_m"], r["r_mean_sem_m"])}</td><td class="num">{pm(r["n_particles"], r["n_particles_sem"])}'
            f'</td><td class="num">{pm(r["c_total_cm_s"], r["c_total_sem_cm_s"])}</td><td class="num">'
            f"{pm(r['c_local_cm_s'], r['c_local_sem_cm_s'])}</td><td></td></tr>"
        )
    out.append(
        '</tbody><tbody><tr class="subhead"><th>Pair</th><th>v<sub>imp</sub> [cm s<sup>−1</sup>]</th>'
        "<th>v<sub>esc</sub> [cm s<sup>−1</sup>]</th><th>v<sub>imp</sub>/v<sub>esc</sub></th>"
        "<th>Impacts/orbit</th><th>Contacts/orbit</th></tr>"
    )
    for r in (r for r in rows if r["kind"] == "pair"):
        out.append(
            f'<tr><td class="label">{esc(r["row"].capitalize())}</td><td class="num">'
            f'{pm(r["v_imp_cm_s"], r["v_imp_sem_cm_s"])}</td><td class="num">{pm(r["v_esc_cm_s"], r["v_esc_sem_cm_s"])}'
            f'</td><td class="num">{pm(r["v_imp_over_v_esc"], r["v_imp_over_v_esc_sem"])}</td><td class="num">'
            f'{pm(r["impacts_per_orbit"], r["impacts_per_orbit_sem"])}</td><td class="num">'
            f"{pm(r['contacts_per_orbit'], r['contacts_per_orbit_sem'])}</td></tr>"
        )
    out.append("</tbody></table>")
    return "\n".join(out) + "\n"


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
        renderer: Callable[[], str]
        if table in ("table1", "table2"):
            reference = read_csv(reference_dir / f"{table}.csv")
            rows = distance_rows(analyses, reference)
            bootstrap = json.loads(first.attrs.get("bootstrap_json", "{}")) or info.get("bootstrap", {})

            def renderer() -> str:
                return distance_html(table, rows, analyses, reference, info, bootstrap)

        elif table == "table3":
            reference = read_csv(reference_dir / "table3.csv")
            rows = steady_rows(analyses, reference, steady_a)

            def renderer() -> str:
                return steady_html(rows, analyses, info, steady_a)

        else:
            if len(dataset_paths) != 1 or "sizes" not in analyses:
                raise ValueError("table4 needs the sizes analysis and the sizes dataset")
            with xr.open_dataset(dataset_paths[0]) as ds:
                dataset = ds.load()
            rows = sizes_rows(dataset, analyses["sizes"], steady_a)

            def renderer() -> str:
                return sizes_html(rows, analyses["sizes"], dataset, info)

        frame = pd.DataFrame(rows)
        frame.insert(0, "survey", info["label"])
        Path(csv_out).parent.mkdir(parents=True, exist_ok=True)
        frame.to_csv(csv_out, index=False, float_format="%.6g")
        Path(html_out).parent.mkdir(parents=True, exist_ok=True)
        Path(html_out).write_text(renderer(), encoding="utf-8")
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

"""The survey's report: ONE self-contained HTML file (figures embedded as data: URIs, the style inline) with
every table (results/tables/tableN.html) and figure (results/figures/figNN.png), its caption
(reports/captions/), the paper comparison, the runs and CPU-hours each item rests on, what each effect costs
(results/bench/effects.json, from `ringsim bench --json`), accuracy against cost (results/bench/accuracy_cost.json
from `ringsim bench --study accuracy --json`, and its figure results/figures/accuracy_cost.png), Table 2 at the
paper's fidelity from the summaries committed under reports/table2/ (with results/figures/onset_fraction.png),
and the configuration and provenance of the survey.
The page is reports/templates/report.html, its items' HTML and wording reports/templates/items.html (Jinja2);
this script gathers their data.

Outside Snakemake, in a folder whose results/ holds a finished survey (the experiments of each item are those of
ringsim.survey.plan, TABLE_EXPERIMENTS and FIGURE_EXPERIMENTS):
  python workflow/scripts/report.py --results results --config config/config.yaml -o results/report.html
  python workflow/scripts/report.py --results /tmp/smokerun/results --config config/smoke.yaml \\
      --figures /tmp/some_pngs --bench /tmp/bench.json --accuracy /tmp/accuracy.json -o /tmp/report.html
"""

import argparse
import base64
import datetime
import json
import math
import os
import re
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

# Snakemake runs a copy of this file from .snakemake/scripts/: its `snakemake` object knows the real folder
_sm = globals().get("snakemake")
sys.path.insert(0, str(_sm.scriptdir) if _sm is not None else str(Path(__file__).resolve().parent))

from _script import REPO, logged, plan_from_config  # noqa: E402
from _text import (  # noqa: E402
    esc,
    first_existing,
    is_number,
    num,
    read_csv,
    same_label,
    sig,
    templates,
)

PAPER = "Karjalainen, R. and Salo, H. (2004), Gravitational accretion of particles in Saturn's rings"


# --------------------------------------------------------------------------------------------------------------------
# Text


def _inline(text: str) -> str:
    """Escaped text with `code`, **bold**, *emphasis*, x_{sub}, x^{sup} and one-character subscripts (r_p)."""
    codes: list[str] = []

    def keep(match: re.Match[str]) -> str:
        codes.append(f"<code>{esc(match.group(1))}</code>")
        return f"\x00{len(codes) - 1}\x00"

    text = re.sub(r"`([^`]+)`", keep, text)
    text = esc(text)
    text = re.sub(r"\*\*(.+?)\*\*", r"<strong>\1</strong>", text)
    text = re.sub(r"(?<![\w*])\*(?!\s)(.+?)(?<!\s)\*(?![\w*])", r"<em>\1</em>", text)
    text = re.sub(r"_\{([^{}]+)\}", r"<sub>\1</sub>", text)
    text = re.sub(r"\^\{([^{}]+)\}", r"<sup>\1</sup>", text)
    text = re.sub(r"(?<=[^\W_])_([A-Za-z0-9])(?![A-Za-z0-9_])", r"<sub>\1</sub>", text)
    return re.sub("\x00(\\d+)\x00", lambda m: codes[int(m.group(1))], text)


def markdown(text: str) -> tuple[str, str]:
    """(title, HTML) of a caption: an optional first line '# title', then paragraphs and '- ' lists."""
    lines = text.strip().splitlines()
    title = ""
    if lines and lines[0].startswith("# "):
        title = lines.pop(0)[2:].strip()
    blocks = re.split(r"\n\s*\n", "\n".join(lines).strip())
    out = []
    for block in (b for b in blocks if b.strip()):
        rows = [r.strip() for r in block.splitlines()]
        if all(r.startswith("- ") for r in rows):
            out.append("<ul>" + "".join(f"<li>{_inline(r[2:])}</li>" for r in rows) + "</ul>")
        else:
            out.append(f"<p>{_inline(' '.join(rows))}</p>")
    return _inline(title), "\n".join(out)


def caption(captions_dir: Path, name: str) -> tuple[str, str]:
    for suffix in (".md", ".txt"):
        path = captions_dir / f"{name}{suffix}"
        if path.is_file():
            return markdown(path.read_text(encoding="utf-8"))
    raise FileNotFoundError(f"no caption {name}.md or {name}.txt in {captions_dir}")


# --------------------------------------------------------------------------------------------------------------------
# What each item rests on


class Survey:
    """The analyses' attributes: runs, CPU-hours and provenance per experiment; and the survey's distinct runs
    (a scene two experiments share is simulated once but counts in each experiment)."""

    def __init__(self, analysis_paths: Sequence[str], run_files: Sequence[str] = ()) -> None:
        import netCDF4
        import xarray as xr

        self.distinct_runs = len(set(run_files))
        self.distinct_hours = 0.0
        for path in sorted(set(run_files)):
            with netCDF4.Dataset(path) as run:
                self.distinct_hours += float(run.getncattr("wall_seconds")) / 3600.0

        self.attrs: dict[str, dict[str, Any]] = {}
        self.values: dict[str, list[str]] = {}
        self.a_km: dict[str, list[int]] = {}
        for path in analysis_paths:
            with xr.open_dataset(path) as ds:
                name = str(ds.attrs.get("experiment") or Path(path).stem)
                self.attrs[name] = dict(ds.attrs)
                self.values[name] = [str(v) for v in ds["value"].values]
                self.a_km[name] = [int(a) for a in ds["a_km"].values]

    def total_text(self, experiments: Sequence[str]) -> str:
        """The survey's size: distinct simulations and their CPU-hours when the run files are known."""
        if self.distinct_runs:
            return (
                f"{self.distinct_runs} simulations ({self.runs(experiments)} run points of {len(experiments)} "
                f"experiments, shared scenes simulated once), {sig(self.distinct_hours)} CPU-hours"
            )
        return (
            f"{self.runs(experiments)} runs of {len(experiments)} experiments, {sig(self.hours(experiments))} CPU-hours"
        )

    def runs(self, experiments: Sequence[str]) -> int:
        return sum(int(self.attrs[e].get("n_runs", 0)) for e in experiments if e in self.attrs)

    def hours(self, experiments: Sequence[str]) -> float:
        return sum(float(self.attrs[e].get("cpu_hours", 0.0)) for e in experiments if e in self.attrs)

    def distinct(self, key: str) -> list[str]:
        return sorted({str(a.get(key, "")) for a in self.attrs.values() if a.get(key, "") != ""})

    def rests(self, experiments: Sequence[str], label: str, reduced: bool) -> dict[str, Any]:
        """What an item rests on: its experiments' runs and CPU-hours."""
        missing = [e for e in experiments if e not in self.attrs]
        if missing:
            raise ValueError(f"no analysis of {', '.join(missing)} among the inputs")
        return {
            "label": label,
            "reduced": reduced,
            "experiments": list(experiments),
            "runs": self.runs(experiments),
            "hours": self.hours(experiments),
        }


# --------------------------------------------------------------------------------------------------------------------
# The items' data (their HTML and wording: reports/templates/items.html)


def data_uri(path: Path, kind: str) -> str:
    """An image embedded in the page, refused unless the file is the kind it claims (png or gif)."""
    data = path.read_bytes()
    if not data.startswith({"png": (b"\x89PNG\r\n\x1a\n",), "gif": (b"GIF87a", b"GIF89a")}[kind]):
        raise ValueError(f"{path} is not a {kind.upper()} file")
    return f"data:image/{kind};base64," + base64.b64encode(data).decode("ascii")


def comparison(table: str, csv_path: Path) -> dict[str, Any]:
    """What a table's paper-comparison note says, from the table's CSV."""
    rows = read_csv(csv_path)
    out: dict[str, Any] = {"table": table, "rows": len(rows)}
    if table in ("table1", "table2"):
        compared = [r for r in rows if math.isfinite(num(r.get("begins_km_paper")))]
        out["compared"], out["kinds"] = len(compared), []
        for kind, what in (("begins", "accretion begins"), ("continuous", "continuous accretion")):
            diffs = [d for d in (num(r.get(f"{kind}_km_diff")) for r in compared) if math.isfinite(d)]
            stats = (
                {"n": len(diffs), "min": min(diffs), "max": max(diffs), "mean": sum(diffs) / len(diffs)}
                if diffs
                else None
            )
            out["kinds"].append((what, stats))
    elif table == "table3":
        out["diffs"] = [d for d in (num(r.get("L_over_lambda_cr_diff")) for r in rows) if math.isfinite(d)]
        out["at"] = [f"{int(a):,}" for a in sorted({r["a_km"] for r in rows})]
    return out


def item(kind: str, name: str, path: Path, captions_dir: Path, rests: Mapping[str, Any]) -> dict[str, Any]:
    """A table (kind 'Table', path its CSV beside its HTML fragment) or a figure ('Figure', path its PNG)."""
    title, text = caption(captions_dir, name)
    out = {
        "id": name,
        "heading": f"{kind} {int(re.sub(r'[^0-9]', '', name))}. {title}",
        "caption": text,
        "rests": rests,
    }
    if kind == "Table":
        out.update(fragment=path.with_suffix(".html").read_text(encoding="utf-8"), comparison=comparison(name, path))
    else:
        out["uri"] = data_uri(path, "png")
    return out


def movie_item(gif: Path, captions_dir: Path) -> dict[str, Any]:
    """The movie of workflow/scripts/movie.py with what it shows and why it was chosen (movie.json beside it)."""
    about = json.loads(gif.with_suffix(".json").read_text(encoding="utf-8"))
    title, text = caption(captions_dir, "movie")
    shown = "/".join(Path(about["run"]).parts[-3:])
    return {
        "heading": "A run to watch",
        "uri": data_uri(gif, "gif"),
        "title": title,
        "caption": text,
        "shown": shown,
        "a_km": about["a_km"],
        "frames": about["frames"],
        "why": about["why"],
    }


def fidelity_item(
    summaries: Sequence[str],
    png: Path,
    reference_csv: Path,
    analyses: Sequence[str],
    captions_dir: Path,
    bootstrap: Mapping[str, Any],
) -> dict[str, Any]:
    """The committed per-run summaries of the Table 2 survey at the paper's fidelity (reports/table2/, ringsim
    .onsets): each row's accretion distances with bootstrap intervals beside the paper's and this survey's, the
    runs, core-hours and machine, and the fraction of seeds that accrete (onset_fraction.png)."""
    import xarray as xr

    from ringsim.diagnostics import onsets

    title, text = caption(captions_dir, "onset_fraction")
    paper = {(r["experiment"], r["value"]): r for r in read_csv(reference_csv)}
    this_survey: dict[str, float] = {}
    for path in analyses:
        with xr.open_dataset(path) as ds:
            if ds.attrs.get("experiment") == "standard":
                this_survey = {k: float(ds[k].values[0]) for k in ds.data_vars if k.endswith("_km")}
    samples, conf = int(bootstrap.get("samples", 1000)), float(bootstrap.get("confidence", 0.68))
    rows = []
    for path in summaries:
        table = onsets.read_csv(path)
        prov = table.provenance
        for experiment, value in table.values():
            runs = table.select(experiment, value)
            d = onsets.distances(runs, samples, conf, int(bootstrap.get("seed", 1)))
            ref = paper.get(("restitution", "bridges") if experiment == "standard" else (experiment, value), {})
            kinds = []
            for kind in ("begins", "continuous"):
                ours = tuple(this_survey.get(f"{kind}{part}_km", math.nan) for part in ("", "_lo", "_hi"))
                kinds.append(
                    {
                        "ours": d[kind],
                        "lo": d.get(f"{kind}_lo", math.nan),
                        "hi": d.get(f"{kind}_hi", math.nan),
                        "paper": num(ref.get(f"{kind}_km")),
                        "survey": ours if experiment == "standard" and this_survey else None,
                    }
                )
            rows.append(
                {
                    "row": experiment if value == "all" else f"{experiment} {value}",
                    "kinds": kinds,
                    "runs": len(runs),
                    "distances": len({r["a_km"] for r in runs}),
                    "seeds": len({r["seed"] for r in runs}),
                    "stopped": sum(r["stopped_early"] for r in runs),
                    "hours": sum(r["wall_seconds"] for r in runs) / 3600,
                    "cpu": prov.get("cpu", ""),
                    "version": prov.get("ringsim_version", ""),
                    "commit": prov.get("git_commit", ""),
                    "written": prov.get("written", ""),
                    "status": prov.get("status", "complete"),
                }
            )
    return {
        "heading": "Table 2 at the paper's fidelity",
        "rows": rows,
        "confidence": conf,
        "uri": data_uri(png, "png"),
        "title": title,
        "caption": text,
    }


def bench_results(bench_path: Path) -> list[tuple[dict[str, Any], list[tuple[str, dict[str, Any]]]]]:
    """`ringsim bench --json` output (one result or a list): each result with its variants as (name, row)."""
    data = json.loads(bench_path.read_text(encoding="utf-8"))
    out = []
    for res in data if isinstance(data, list) else [data]:
        if not isinstance(res, dict) or "variants" not in res:
            raise ValueError(f"{bench_path}: expected the output of `ringsim bench --json` (a dict with 'variants')")
        variants = res["variants"]
        if isinstance(variants, dict):
            out.append((res, list(variants.items())))
        else:
            out.append((res, [(str(v.get("name", v.get("variant", i))), v) for i, v in enumerate(variants)]))
    return out


def measured_scale(config_json: str, run_files: Sequence[str]) -> dict[str, float] | None:
    """This survey's own runs against the planner's cost model: measured CPU-hours, model hours, their ratio (None
    without run files or when the configuration does not plan)."""
    import netCDF4

    from ringsim.survey.cost import model_seconds
    from ringsim.survey.plan import plan

    if not run_files:
        return None
    try:
        runs = {run.path: run for run in plan(json.loads(config_json)).runs.values()}
    except (ValueError, KeyError, TypeError):
        return None
    measured = model = 0.0
    counted = 0
    for path in sorted(set(run_files)):
        run = next((r for p, r in runs.items() if path.endswith(p)), None)
        if run is None:
            continue
        with netCDF4.Dataset(path) as ds:
            measured += float(ds.getncattr("wall_seconds"))
        model += model_seconds(run.scene, run.settings.orbits)
        counted += 1
    if not counted or model <= 0:
        return None
    return {"runs": counted, "measured_hours": measured / 3600, "model_hours": model / 3600, "ratio": measured / model}


def accuracy_item(
    accuracy_path: Path, png: Path, captions_dir: Path, scale: Mapping[str, float] | None
) -> dict[str, Any]:
    """The accuracy-versus-cost study (`ringsim bench --study accuracy --json`): its figure, one row per knob value
    (cost, pair evaluations, errors), what is not measured and why, and the paper survey's core-hours estimated
    from the measured costs: the study's, and this survey's own runs (`scale`, from measured_scale)."""
    data = json.loads(accuracy_path.read_text(encoding="utf-8"))
    if not isinstance(data, dict) or data.get("study") != "accuracy" or "rows" not in data:
        raise ValueError(f"{accuracy_path}: expected the output of `ringsim bench --study accuracy --json`")
    title, text = caption(captions_dir, "accuracy_cost")
    knob_of = {k["knob"]: k for k in data["knobs"]}
    rows, previous = [], None
    for row in data["rows"]:  # (the knob's name on its first row, the value's marks, the row)
        several = len(knob_of.get(row["knob"], {}).get("values", [])) > 1
        flags = (("default", row.get("default")), ("most accurate", row.get("most_accurate") and several))
        name = row.get("label", row["knob"]) if row["knob"] != previous else ""
        rows.append((name, [m for m, on in flags if on], row))
        previous = row["knob"]
    return {"title": title, "caption": text, "uri": data_uri(png, "png"), "rows": rows, "data": data, "scale": scale}


# The experiments that vary one numerical knob alone: (the knob as the accuracy table names it, its scene key, its
# most accurate value: a rule over numbers, or the value itself where the values are words).
ACCRETION_KNOBS: dict[str, tuple[str, str, Any]] = {
    "omega0": ("ω<sub>0</sub>/Ω", "impacts.omega0_over_omega", max),
    "steps_per_impact": ("RK4 steps per impact", "steps_per_impact", max),
    "gravity_dt": ("ΔT [orbits]", "gravity.dt_orbits", min),
    "particles": ("N", "n_particles", max),
    "gravity_expansion": ("gravity expansion", "gravity.expansion", "linear"),
    "stepping": ("stepping scheme", "stepping", "paper"),
    "gravity_precision": ("gravity precision", "gravity.precision", "double"),
    "integrator": ("contact integrator", "integrator", "rk4_split"),
}


def _most_accurate(rule: Any, labels: list[str]) -> str | None:
    """The knob's most accurate value among the experiment's labels, None where it has none (a configuration may
    label numeric values in words, or leave the most accurate word out)."""
    if isinstance(rule, str):
        return rule if rule in labels else None
    return rule(labels, key=float) if all(is_number(v) for v in labels) else None


def accretion_item(analysis_paths: Sequence[str], config_json: str) -> dict[str, Any] | None:
    """The accretion outcome's and the steady state's c_total deviation from each knob's most accurate value, from
    the survey's own runs of the experiments that vary one numerical knob alone
    (ringsim.diagnostics.analysis.accretion_deviation, in ACCRETION_KNOBS' order); None when it has none of them."""
    import xarray as xr

    from ringsim.diagnostics.analysis import accretion_deviation
    from ringsim.scene import Scene

    config = json.loads(config_json)
    base = Scene.standard().with_values(config.get("scene") or {})
    steady_a_km = (config.get("steady_state") or {}).get("a_km")
    by_experiment = {}
    for path in analysis_paths:
        with xr.open_dataset(path) as ds:
            experiment = str(ds.attrs.get("experiment") or Path(path).stem)
            if experiment in ACCRETION_KNOBS:
                by_experiment[experiment] = ds.load()
    rows: list[tuple[str, dict[str, Any]]] = []
    runs, hours, included, missing = 0, 0.0, [], []
    for experiment, (knob, key, rule) in ACCRETION_KNOBS.items():  # in the accuracy table's order
        ds = by_experiment.get(experiment)
        labels = [str(v) for v in ds["value"].values] if ds is not None else []
        reference = _most_accurate(rule, labels) if len(labels) >= 2 else None
        if ds is None or reference is None:
            missing.append(knob)
            continue
        included.append(experiment)
        node: Any = base
        for part in key.split("."):
            node = getattr(node, part)
        runs += int(ds.attrs.get("n_runs", 0))
        hours += float(ds.attrs.get("cpu_hours", 0.0))
        for k, row in enumerate(accretion_deviation(ds, reference, steady_a_km)):
            flags = (("default", same_label(row["value"], node)), ("most accurate", row["reference"]))
            rows.append((knob if k == 0 else "", {**row, "marks": [mark for mark, on in flags if on]}))
    if not rows:
        return None
    where = f"{float(steady_a_km):,.0f} km" if steady_a_km is not None else "the steady-state distance"
    return {
        "heading": ACCRETION_HEADING,
        "rows": rows,
        "missing": missing,
        "included": included,
        "runs": runs,
        "hours": hours,
        "steady_where": where,
    }


ACCRETION_HEADING = "Accretion outcome and steady state against each knob"


def accretion_outcome_section(
    analysis_paths: Sequence[str], config_json: str, label: str, reduced: bool, folders: Sequence[str] = ()
) -> str:
    """accretion_item's HTML ('' when the configuration has no knob experiment to compare)."""
    data = accretion_item(analysis_paths, config_json)
    if data is None:
        return ""
    return str(
        templates(folders, "items.html").get_template("items.html").module.accretion(data, survey_span(label, reduced))
    )


def survey_span(label: str, reduced: bool) -> str:
    return f'<span class="survey">{esc(label)}</span>' + (" (reduced: see the banner)" if reduced else "")


def compact_json(value: Any, indent: int = 0, width: int = 100) -> str:
    """Pretty-printed JSON that keeps a list or mapping on one line when it fits in `width` characters."""
    flat = json.dumps(value, sort_keys=True)
    if not isinstance(value, (dict, list)) or len(flat) + indent <= width:
        return flat
    pad = " " * (indent + 2)
    if isinstance(value, dict):
        items = [
            f"{pad}{json.dumps(k)}: {compact_json(v, indent + 2, width).lstrip()}" for k, v in sorted(value.items())
        ]
        return "{\n" + ",\n".join(items) + "\n" + " " * indent + "}"
    items = [pad + compact_json(v, indent + 2, width).lstrip() for v in value]
    return "[\n" + ",\n".join(items) + "\n" + " " * indent + "]"


def provenance_item(survey: Survey, config_json: str, info: Mapping[str, Any], built: str) -> dict[str, Any]:
    bootstrap = info.get("bootstrap", {})
    facts = [
        ("Survey", f"{esc(info.get('label', ''))} (<code>{esc(info.get('survey', ''))}</code>)"),
        ("Reduced", esc(info.get("reduced") or "no: the paper's survey")),
        ("ringsim version", esc(", ".join(survey.distinct("ringsim_version")) or "unknown")),
        ("git commit", esc(", ".join(survey.distinct("git_commit")) or "unknown")),
        ("CPU", esc("; ".join(survey.distinct("cpu")) or "unknown")),
        ("Runs", esc(survey.total_text(list(survey.attrs)))),
        (
            "Bootstrap",
            f"{int(bootstrap.get('samples', 0))} resamples of the seeds, {float(bootstrap.get('confidence', 0)):.0%} "
            f"intervals, random seed {esc(bootstrap.get('seed', '–'))}"
            if bootstrap
            else "–",
        ),
        ("Report built", esc(built)),
    ]
    experiments = []
    for name, a in survey.attrs.items():
        a_km = survey.a_km[name]
        where = f"{min(a_km):,}–{max(a_km):,}" if len(a_km) > 1 else f"{a_km[0]:,}" if a_km else "–"
        experiments.append(
            {
                "name": name,
                "description": a.get("description", ""),
                "dim": str(a.get("dim", "") or ""),
                "values": survey.values[name],
                "where": where,
                "runs": int(a.get("n_runs", 0)),
                "hours": a.get("cpu_hours"),
            }
        )
    described = any(e["description"] for e in experiments)
    return {
        "facts": facts,
        "described": described,
        "experiments": experiments,
        "config": compact_json(json.loads(config_json)),
    }


# --------------------------------------------------------------------------------------------------------------------
# The report


def write_report(
    tables: Sequence[str],
    figures: Sequence[str],
    analyses: Sequence[str],
    bench: str,
    config_json: str,
    table_experiments: Mapping[str, Sequence[str]],
    figure_experiments: Mapping[str, Sequence[str]],
    captions_dirs: Sequence[str],
    template_dirs: Sequence[str],
    info: Mapping[str, Any] | None,
    output: str,
    log: str | None,
    run_files: Sequence[str] = (),
    accuracy: str | None = None,
    accuracy_figure: str | None = None,
    fidelity: Sequence[str] = (),
    onset_figure: str | None = None,
    reference_csv: str | None = None,
    movie: str | None = None,
) -> None:
    with logged(log) as logger:
        captions_dir = first_existing([*captions_dirs, REPO / "reports" / "captions"], "fig01.md", "captions")
        env = templates(template_dirs, "report.html")
        survey = Survey(analyses, run_files)
        if not info:
            info = json.loads(next(iter(survey.attrs.values()))["survey_json"])
        label, reduced = str(info.get("label", "")), str(info.get("reduced") or "")
        counts = f"{len(analyses)} analyses, {len(tables)} tables, {len(figures)} figures"
        logger.info(
            "report of the %s: %s; captions from %s, templates from %s",
            label,
            counts,
            captions_dir,
            env.loader.searchpath[0],
        )
        table_files = {Path(p).name: Path(p) for p in tables}
        figure_files = {Path(p).stem: Path(p) for p in figures}
        missing = [
            f"{t}.{ext}"
            for t in table_experiments
            for ext in ("csv", "html")
            if f"{t}.{ext}" not in table_files or not table_files[f"{t}.{ext}"].is_file()
        ]
        missing += [f"{f}.png" for f in figure_experiments if f not in figure_files or not figure_files[f].is_file()]
        if fidelity and not onset_figure:
            missing.append("onset_fraction.png (the paper-fidelity section's figure)")
        if accuracy and not accuracy_figure:
            missing.append("accuracy_cost.png (the accuracy-versus-cost section's figure)")
        if missing:
            raise FileNotFoundError("the report needs " + ", ".join(missing))

        def rests(experiments: Sequence[str]) -> dict[str, Any]:
            return survey.rests(experiments, label, bool(reduced))

        items: dict[str, Any] = {
            "tables": [
                item("Table", t, table_files[f"{t}.csv"], captions_dir, rests(e)) for t, e in table_experiments.items()
            ],
            "figures": [
                item("Figure", f, figure_files[f], captions_dir, rests(e)) for f, e in figure_experiments.items()
            ],
            "fidelity": fidelity_item(
                fidelity,
                Path(onset_figure or ""),
                Path(reference_csv or REPO / "reports" / "reference" / "table2.csv"),
                analyses,
                captions_dir,
                info.get("bootstrap", {}),
            )
            if fidelity
            else None,
            "movie": movie_item(Path(movie), captions_dir) if movie else None,
            "accuracy": accuracy_item(
                Path(accuracy), Path(accuracy_figure or ""), captions_dir, measured_scale(config_json, run_files)
            )
            if accuracy
            else None,
            "accretion": accretion_item(analyses, config_json) if accuracy else None,
        }
        contents = [
            ("summary", "Summary", []),
            ("tables", "Tables", [(t["id"], t["heading"]) for t in items["tables"]]),
            ("figures", "Figures", [(f["id"], f["heading"]) for f in items["figures"]]),
            ("costs", "What each effect costs", []),
        ]
        if items["fidelity"]:
            contents[1][2].append(("table2_fidelity", items["fidelity"]["heading"]))
        if items["movie"]:
            contents[2][2].append(("movie", items["movie"]["heading"]))
        if items["accuracy"]:
            sub = [("accuracy_cost", items["accuracy"]["title"])]
            sub += [("accuracy_accretion", ACCRETION_HEADING)] if items["accretion"] else []
            contents.append(("accuracy", "Accuracy versus cost", sub))
        contents.append(("provenance", "Configuration and provenance", []))
        built = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
        page = env.get_template("report.html").render(
            **items,
            label=label,
            reduced=reduced,
            survey_span=survey_span(label, bool(reduced)),
            paper=PAPER,
            total=survey.total_text(list(survey.attrs)),
            versions=", ".join(survey.distinct("ringsim_version")) or "unknown",
            commits=", ".join(survey.distinct("git_commit")) or "unknown",
            built=built,
            contents=contents,
            bench=bench_results(Path(bench)),
            provenance=provenance_item(survey, config_json, info, built),
        )
        out = Path(output)
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = out.with_name(f".{out.name}.tmp-{os.getpid()}")
        try:
            tmp.write_text(page, encoding="utf-8")
            os.replace(tmp, out)
        finally:
            tmp.unlink(missing_ok=True)
        logger.info("wrote %s (%.1f MB)", output, out.stat().st_size / 1e6)


def main() -> None:
    sm = _sm
    if sm is not None:
        write_report(
            list(sm.input.tables),
            list(sm.input.figures),
            list(sm.input.analyses),
            sm.input.bench,
            sm.params.config,
            dict(sm.params.table_experiments),
            dict(sm.params.figure_experiments),
            [sm.params.captions_dir],
            [os.path.dirname(sm.input.templates[0])],
            json.loads(sm.params.survey),
            sm.output[0],
            sm.log[0],
            list(sm.input.runs),
            sm.input.accuracy,
            sm.input.accuracy_figure,
            list(sm.input.fidelity),
            sm.input.onset_figure,
            sm.input.reference_table2,
            sm.input.movie,
        )
        return
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--results", default="results", help="the survey's results folder (default: results)")
    parser.add_argument("--config", required=True, help="the survey's configuration file (e.g. config/smoke.yaml)")
    parser.add_argument("--figures", help="folder of fig01.png ... fig13.png (default: RESULTS/figures)")
    parser.add_argument("--tables", help="folder of tableN.csv/.html (default: RESULTS/tables)")
    parser.add_argument("--bench", help="ringsim bench --json output (default: RESULTS/bench/effects.json)")
    parser.add_argument(
        "--accuracy",
        help="ringsim bench --study accuracy --json output (default: RESULTS/bench/accuracy_cost.json)",
    )
    parser.add_argument("--accuracy-figure", help="its figure (default: the figures folder's accuracy_cost.png)")
    parser.add_argument("--captions", default=str(REPO / "reports" / "captions"), help="the captions folder")
    parser.add_argument("--templates", default=str(REPO / "reports" / "templates"), help="the page's templates")
    parser.add_argument("-o", "--output", help="the report (default: RESULTS/report.html)")
    args = parser.parse_args()
    from ringsim.survey.plan import FIGURE_EXPERIMENTS, TABLE_EXPERIMENTS, survey_info

    plan = plan_from_config(args.config)
    results = Path(args.results)
    tables_dir = Path(args.tables) if args.tables else results / "tables"
    figures_dir = Path(args.figures) if args.figures else results / "figures"
    write_report(
        [str(tables_dir / f"{t}.{ext}") for t in TABLE_EXPERIMENTS for ext in ("csv", "html")],
        [str(figures_dir / f"{f}.png") for f in FIGURE_EXPERIMENTS],
        [str(results / "analysis" / f"{name}.nc") for name in plan.experiments],
        args.bench or str(results / "bench" / "effects.json"),
        json.dumps(plan.config, sort_keys=True),
        TABLE_EXPERIMENTS,
        FIGURE_EXPERIMENTS,
        [args.captions],
        [args.templates],
        survey_info(plan),
        args.output or str(results / "report.html"),
        None,
        [str(results.parent / run.path) for run in plan.runs.values()],
        args.accuracy or str(results / "bench" / "accuracy_cost.json"),
        args.accuracy_figure or str(figures_dir / "accuracy_cost.png"),
        sorted(str(p) for p in (REPO / "reports" / "table2").glob("*.csv")),
        str(figures_dir / "onset_fraction.png"),
        None,
        str(figures_dir / "movie.gif") if (figures_dir / "movie.gif").is_file() else None,
    )


if __name__ == "__main__":
    main()

"""The survey's report: ONE self-contained HTML file (figures embedded as data: URIs, the style inline) with
every table (results/tables/tableN.html) and figure (results/figures/figNN.png), its caption
(reports/captions/), the paper comparison, the runs and CPU-hours each item rests on, what each effect costs
(results/bench/effects.json, from `ringsim bench --json`), accuracy against cost (results/bench/accuracy_cost.json
from `ringsim bench --study accuracy --json`, and its figure results/figures/accuracy_cost.png), Table 2 at the
paper's fidelity from the summaries committed under reports/table2/ (with results/figures/onset_fraction.png),
and the configuration and provenance of the survey.
The page is reports/template.html with its $placeholders filled in.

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
import string
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

# Snakemake runs a copy of this file from .snakemake/scripts/: its `snakemake` object knows the real folder
_sm = globals().get("snakemake")
sys.path.insert(0, str(_sm.scriptdir) if _sm is not None else str(Path(__file__).resolve().parent))

from _script import REPO, logged, plan_from_config  # noqa: E402
from _text import (  # noqa: E402
    NOT_MEASURED,
    PAPER_SHORT,
    esc,
    first_existing,
    is_number,
    read_csv,
    same_label,
    sci,
    sig,
    signed,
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

    def rests_on(self, experiments: Sequence[str], label: str, reduced: bool) -> str:
        missing = [e for e in experiments if e not in self.attrs]
        if missing:
            raise ValueError(f"no analysis of {', '.join(missing)} among the inputs")
        which = ", ".join(experiments)
        survey = f"{esc(label)}" + (" (reduced: see the banner)" if reduced else "")
        return (
            f'<p class="rests">{survey}; rests on: {self.runs(experiments)} runs (experiments {esc(which)}), '
            f"{sig(self.hours(experiments))} CPU-hours.</p>"
        )


# --------------------------------------------------------------------------------------------------------------------
# Sections


def _num(row: Mapping[str, Any], key: str) -> float:
    try:
        value = float(row.get(key, math.nan))
    except (TypeError, ValueError):
        return math.nan
    return value


def comparison_note(table: str, csv_path: Path) -> str:
    """A sentence on how ours compares with the paper, from the table's CSV."""
    rows = read_csv(csv_path)
    source = f"The paper's values: {PAPER_SHORT}, Table {table[-1]}, as transcribed in reports/reference/{table}.csv"
    if table in ("table1", "table2"):
        parts = []
        compared = [r for r in rows if math.isfinite(_num(r, "begins_km_paper"))]
        for kind, what in (("begins", "accretion begins"), ("continuous", "continuous accretion")):
            diffs = [_num(r, f"{kind}_km_diff") for r in compared]
            diffs = [d for d in diffs if math.isfinite(d)]
            if diffs:
                mean = sum(diffs) / len(diffs)
                parts.append(
                    f"{what}: found in {len(diffs)} of these rows, ours − paper from {signed(min(diffs))} to "
                    f"{signed(max(diffs))} km (mean {signed(mean)} km)"
                )
            else:
                parts.append(f"{what}: not found within this survey's grid in any of them")
        text = (
            f"{len(compared)} of the {len(rows)} rows have a value in the paper; " + "; ".join(parts) + ". "
            "A positive difference means accretion farther out than in the paper."
        )
    elif table == "table3":
        diffs = [_num(r, "L_over_lambda_cr_diff") for r in rows]
        diffs = [d for d in diffs if math.isfinite(d)]
        at = sorted({r["a_km"] for r in rows})
        text = (
            "Only L/λ<sub>cr</sub> is compared (the other columns of the paper's Table 3 are held out of our copy); "
            + (
                f"ours − paper from {signed(min(diffs), 2)} to {signed(max(diffs), 2)} over {len(diffs)} rows"
                if diffs
                else "no row has a value of both"
            )
            + f", ours at a = {', '.join(f'{int(a):,}' for a in at)} km, the paper's at 130,000 km."
        )
    else:
        text = (
            "Nothing is compared: the paper's Table 4 is held out of our copy of the paper, as an independent "
            "check of the simulator."
        )
        source = f"The paper: {PAPER_SHORT}, Table 4 (values held out)"
    return f'<p class="note">Paper comparison. {text} {source}.</p>'


def table_section(
    table: str,
    tables: Mapping[str, Path],
    captions_dir: Path,
    survey: Survey,
    experiments: Sequence[str],
    label: str,
    reduced: bool,
) -> tuple[str, str]:
    title, text = caption(captions_dir, table)
    fragment = tables[f"{table}.html"].read_text(encoding="utf-8")
    heading = f"Table {int(table[5:])}. {title}"
    body = (
        f'<section class="item" id="{table}">\n<h3>{heading}</h3>\n<div class="scroll">\n{fragment}</div>\n'
        f'<div class="caption">{text}</div>\n{comparison_note(table, tables[f"{table}.csv"])}\n'
        f"{survey.rests_on(experiments, label, reduced)}\n</section>"
    )
    return heading, body


def figure_section(
    figure: str,
    png: Path,
    captions_dir: Path,
    survey: Survey,
    experiments: Sequence[str],
    label: str,
    reduced: bool,
) -> tuple[str, str]:
    title, text = caption(captions_dir, figure)
    data = png.read_bytes()
    if not data.startswith(b"\x89PNG\r\n\x1a\n"):
        raise ValueError(f"{png} is not a PNG file")
    uri = "data:image/png;base64," + base64.b64encode(data).decode("ascii")
    heading = f"Figure {int(figure[3:])}. {title}"
    body = (
        f'<section class="item" id="{figure}">\n<h3>{heading}</h3>\n<figure>\n'
        f'<img src="{uri}" alt="{esc(re.sub("<[^>]+>", "", heading))}">\n'
        f"<figcaption>{text}</figcaption>\n</figure>\n{survey.rests_on(experiments, label, reduced)}\n</section>"
    )
    return heading, body


MOVIE_HEADING = "A run to watch"


def movie_section(gif: Path, captions_dir: Path, label: str) -> str:
    """The movie of workflow/scripts/movie.py with what it shows and why it was chosen (movie.json beside it)."""
    data = gif.read_bytes()
    if not data.startswith((b"GIF87a", b"GIF89a")):
        raise ValueError(f"{gif} is not a GIF file")
    about = json.loads(gif.with_suffix(".json").read_text(encoding="utf-8"))
    title, text = caption(captions_dir, "movie")
    uri = "data:image/gif;base64," + base64.b64encode(data).decode("ascii")
    run = Path(about["run"])
    shown = "/".join(run.parts[-3:])
    return (
        f'<section class="item" id="movie">\n<h3>{MOVIE_HEADING}</h3>\n<figure>\n'
        f'<img src="{uri}" alt="{esc(title)}">\n<figcaption><strong>{esc(title)}.</strong> {text} '
        f"This one: {esc(shown)} of the {esc(label)} at a = {about['a_km']:,.0f} km, {about['frames']} snapshots "
        f"({esc(about['why'])}).</figcaption>\n</figure>\n</section>"
    )


FIDELITY_HEADING = "Table 2 at the paper's fidelity"


def _km_with_interval(value: float, lo: float, hi: float) -> str:
    if not math.isfinite(value):
        return "<em>none within the distances run</em>"

    def bound(x: float) -> str:
        return f"{x:,.0f}" if math.isfinite(x) else "beyond the grid"

    return f"{value:,.0f}<br><small>[{bound(lo)}, {bound(hi)}]</small>"


def fidelity_section(
    summaries: Sequence[str],
    png: Path,
    reference_csv: Path,
    analyses: Sequence[str],
    captions_dir: Path,
    label: str,
    bootstrap: Mapping[str, Any],
) -> tuple[str, str]:
    """The committed per-run summaries of the Table 2 survey at the paper's fidelity (reports/table2/, ringsim
    .onsets): each row's accretion distances with bootstrap intervals beside the paper's and this survey's, the
    runs, core-hours and machine, and the fraction of seeds that accrete (onset_fraction.png)."""

    import xarray as xr

    from ringsim.diagnostics import onsets

    title, text = caption(captions_dir, "onset_fraction")
    paper = {(r["experiment"], r["value"]): r for r in read_csv(reference_csv)}
    this_survey: dict[str, Any] = {}
    for path in analyses:
        with xr.open_dataset(path) as ds:
            if ds.attrs.get("experiment") == "standard":
                this_survey = {k: float(ds[k].values[0]) for k in ds.data_vars if k.endswith("_km")}
    samples, conf = int(bootstrap.get("samples", 1000)), float(bootstrap.get("confidence", 0.68))
    seed = int(bootstrap.get("seed", 1))
    rows = []
    for path in summaries:
        table = onsets.read_csv(path)
        prov = table.provenance
        for experiment, value in table.values():
            runs = table.select(experiment, value)
            d = onsets.distances(runs, samples, conf, seed)
            key = ("restitution", "bridges") if experiment == "standard" else (experiment, value)
            ref = paper.get(key, {})
            cells = [f'<td class="label">{esc(experiment if value == "all" else f"{experiment} {value}")}</td>']
            for kind in ("begins", "continuous"):
                lo, hi = d.get(f"{kind}_lo", math.nan), d.get(f"{kind}_hi", math.nan)
                cells.append(f'<td class="num">{_km_with_interval(d[kind], lo, hi)}</td>')
                paper_km = _num(ref, f"{kind}_km")
                cells.append(f'<td class="num">{f"{paper_km:,.0f}" if math.isfinite(paper_km) else ""}</td>')
                if experiment == "standard" and this_survey:
                    ours = this_survey.get(f"{kind}_km", math.nan)
                    lo, hi = this_survey.get(f"{kind}_lo_km", math.nan), this_survey.get(f"{kind}_hi_km", math.nan)
                    cells.append(f'<td class="num">{_km_with_interval(ours, lo, hi)}</td>')
                else:
                    cells.append('<td class="num"></td>')
            a_km = sorted({r["a_km"] for r in runs})
            seeds = sorted({r["seed"] for r in runs})
            stopped = sum(r["stopped_early"] for r in runs)
            cells.append(
                f'<td class="num">{len(runs)}<br><small>{len(a_km)} distances × ≤ {len(seeds)} seeds</small></td>'
            )
            cells.append(f'<td class="num">{stopped}</td>')
            cells.append(f'<td class="num">{sig(sum(r["wall_seconds"] for r in runs) / 3600)}</td>')
            status = prov.get("status", "complete")
            cells.append(
                f"<td><small>{esc(prov.get('cpu', ''))}; ringsim {esc(prov.get('ringsim_version', ''))} "
                f"{esc(prov.get('git_commit', ''))}; {esc(prov.get('written', ''))}; {esc(status)}</small></td>"
            )
            rows.append("<tr>" + "".join(cells) + "</tr>")
    head = (
        '<table class="ringsim-table distances" id="table2-fidelity"><thead><tr><th rowspan="2">Row</th>'
        '<th colspan="3">Accretion begins [km]</th><th colspan="3">Continuous accretion [km]</th>'
        '<th rowspan="2">Runs</th><th rowspan="2">Stopped at accretion</th><th rowspan="2">Core-hours</th>'
        '<th rowspan="2">Machine, software, written</th></tr><tr>'
        + f"<th>paper fidelity</th><th>paper</th><th>{esc(label)}</th>" * 2
        + "</tr></thead><tbody>"
    )
    table_html = head + "\n".join(rows) + "</tbody></table>"
    data = png.read_bytes()
    uri = "data:image/png;base64," + base64.b64encode(data).decode("ascii")
    body = (
        f'<section class="item" id="table2_fidelity">\n<h3>{FIDELITY_HEADING}</h3>\n<div class="scroll">\n'
        f'{table_html}\n</div>\n<p class="note">In brackets the {conf:.0%} bootstrap interval over seeds. '
        "The paper-fidelity rows come from the per-run summaries committed under reports/table2/ (config/table2.yaml, "
        "docs/table2.md), not from this survey's runs.</p>\n"
        f'<figure>\n<img src="{uri}" alt="{esc(title)}">\n'
        f"<figcaption><strong>{esc(title)}.</strong> {text}</figcaption>\n</figure>\n</section>"
    )
    return FIDELITY_HEADING, body


def bench_section(bench_path: Path, label: str) -> str:
    data = json.loads(bench_path.read_text(encoding="utf-8"))
    results = data if isinstance(data, list) else [data]
    parts = [
        "<p>Wall time per orbital period of the standard scene with one effect switched at a time "
        "(<code>ringsim bench</code>, paper mode). Each ratio is the variant's time over that of the variant it "
        "is compared with, measured in the same process, so a shared or throttled machine shifts all numbers "
        "alike; the counters are those of one run: impacts, contact-pair and gravity-pair evaluations.</p>"
    ]
    for k, res in enumerate(results):
        if not isinstance(res, dict) or "variants" not in res:
            raise ValueError(f"{bench_path}: expected the output of `ringsim bench --json` (a dict with 'variants')")
        variants = res["variants"]
        if isinstance(variants, dict):
            items = list(variants.items())
        else:
            items = [(str(v.get("name", v.get("variant", i))), v) for i, v in enumerate(variants)]
        cap = (
            f"<strong>What each effect costs{f' ({k + 1})' if len(results) > 1 else ''}.</strong> "
            f"a = {float(res.get('a_km', math.nan)):,.0f} km, {esc(res.get('mode', ''))} mode, median of "
            f"{esc(res.get('repeats', '?'))} runs of {sig(res.get('orbits_per_run'))} orbits each; CPU: "
            f'{esc(res.get("cpu", "unknown"))}. Measured for the <span class="survey">{esc(label)}</span> with '
            "its bench settings (the scene is the paper's standard case whatever the survey)."
        )
        rows = []
        for name, row in items:
            if "error" in row:
                name = f"{name} (not measured: {row['error']})"
            rows.append(
                f'<tr><td class="label">{esc(name)}</td><td class="num">{sig(row.get("s_per_orbit"))}</td>'
                f'<td class="num">{sig(row.get("ratio"))}</td><td>{esc(row.get("relative_to", ""))}</td>'
                f'<td class="num">{_count(row.get("impacts"))}</td><td class="num">{_count(row.get("contact_pairs"))}'
                f'</td><td class="num">{_count(row.get("gravity_pairs"))}</td></tr>'
            )
        parts.append(
            f'<div class="scroll"><table class="ringsim-table bench"><caption>{cap}</caption><thead><tr>'
            "<th>Variant</th><th>Wall time [s per orbit]</th><th>Ratio</th><th>Relative to</th><th>Impacts</th>"
            "<th>Contact pairs</th><th>Gravity pairs</th></tr></thead><tbody>"
            + "".join(rows)
            + "</tbody></table></div>"
        )
    return "\n".join(parts)


ACCURACY_ERRORS = (
    ("eps_n", "ε<sub>n</sub> error"),
    ("eps_n_change", "ε<sub>n</sub> change"),
    ("energy", "|ΔE/E| per orbit"),
    ("aggregate_spin", "Aggregate spin error"),
    ("c_total", "c<sub>total</sub> deviation"),
)


def _value_cell(value: Any) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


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


def accuracy_section(
    accuracy_path: Path, png: Path, captions_dir: Path, label: str, reduced: bool, scale: Mapping[str, float] | None
) -> tuple[str, str]:
    """The accuracy-versus-cost study (`ringsim bench --study accuracy --json`): its figure, one table of every knob
    value (cost, pair evaluations, errors), what is not measured and why, and the paper survey's core-hours
    estimated from the measured costs: the study's, and this survey's own runs (`scale`, from measured_scale)."""
    data = json.loads(accuracy_path.read_text(encoding="utf-8"))
    if not isinstance(data, dict) or data.get("study") != "accuracy" or "rows" not in data:
        raise ValueError(f"{accuracy_path}: expected the output of `ringsim bench --study accuracy --json`")
    title, text = caption(captions_dir, "accuracy_cost")
    image = png.read_bytes()
    if not image.startswith(b"\x89PNG\r\n\x1a\n"):
        raise ValueError(f"{png} is not a PNG file")
    uri = "data:image/png;base64," + base64.b64encode(image).decode("ascii")
    s = data["settings"]
    survey = f'<span class="survey">{esc(label)}</span>' + (" (reduced: see the banner)" if reduced else "")
    rows = []
    knob_of = {k["knob"]: k for k in data["knobs"]}
    previous = None
    for row in data["rows"]:
        knob = knob_of.get(row["knob"], {})
        name = esc(row.get("label", row["knob"])) if row["knob"] != previous else ""
        previous = row["knob"]
        marks = []
        if row.get("default"):
            marks.append("default")
        if row.get("most_accurate") and len(knob.get("values", [])) > 1:
            marks.append("most accurate")
        value = esc(_value_cell(row["value"])) + (f" <small>({', '.join(marks)})</small>" if marks else "")
        if row.get("same_trajectory_as_default"):
            value += " <small>(= default's trajectory)</small>"
        if "not_measured" in row:
            rows.append(
                f'<tr><td class="label">{name}</td><td>{value}</td><td colspan="{3 + len(ACCURACY_ERRORS)}" '
                f'class="na">not measured: {esc(row["not_measured"])}</td></tr>'
            )
            continue
        errors = row.get("errors", {})
        cells = "".join(
            f'<td class="num">{sci(errors.get(key)) if errors.get(key) is not None else NOT_MEASURED}</td>'
            for key, _ in ACCURACY_ERRORS
        )
        rows.append(
            f'<tr><td class="label">{name}</td><td>{value}</td><td class="num">{sig(row.get("s_per_orbit"))}</td>'
            f'<td class="num">{sig(row.get("ratio"))}</td>'
            f'<td class="num">{sci(row.get("pair_evaluations_per_orbit"), 3)}</td>{cells}</tr>'
        )
    table_caption = (
        f"<strong>Accuracy against cost.</strong> {esc(data.get('size', ''))} size of the study: the standard scene at "
        f"a = {float(data.get('a_km', math.nan)):,.0f} km in paper mode, median of {esc(s.get('repeats'))} interleaved "
        f"runs of {float(s.get('orbits', math.nan)):g} orbits per value; ratio to the default setting measured in the "
        "same run; "
        f"CPU: {esc(data.get('cpu', 'unknown'))}; {esc(data.get('software', ''))}. Measured for the {survey}. "
        "– : not measured (see below)."
    )
    header = "".join(f"<th>{h}</th>" for _, h in ACCURACY_ERRORS)
    table = (
        f'<div class="scroll"><table class="ringsim-table accuracy"><caption>{table_caption}</caption><thead><tr>'
        "<th>Knob</th><th>Value</th><th>Wall time [s per orbit]</th><th>Ratio</th><th>Pair evaluations per orbit</th>"
        f"{header}</tr></thead><tbody>" + "".join(rows) + "</tbody></table></div>"
    )
    measures = "".join(f"<li>{esc(text)}.</li>" for text in data.get("measures", {}).values())
    skipped = "".join(
        f"<li><strong>{esc(item['what'])}</strong> for {esc(', '.join(item['knobs']))}: {esc(item['why'])}.</li>"
        for item in data.get("not_measured", [])
    )
    parts = [
        f'<section class="item" id="accuracy_cost">\n<h3>{title}</h3>\n<figure>\n'
        f'<img src="{uri}" alt="{esc(re.sub("<[^>]+>", "", title))}">\n<figcaption>{text}</figcaption>\n</figure>',
        table,
        f'<p class="note">The errors.</p><ul class="note">{measures}</ul>',
        f'<p class="note">Not measured.</p><ul class="note">{skipped}</ul>',
    ]
    est = data.get("survey_estimate")
    if est:
        hours = est.get("core_hours", {})
        modes = " and ".join(f"{sig(h)} core-hours in {esc(mode)} mode" for mode, h in hours.items())
        parts.append(
            f'<p class="note"><strong>The {esc(est.get("label", "paper survey"))}</strong> ({_count(est.get("runs"))} '
            f"runs) on this CPU: {modes} (the planner's model alone, calibrated on another machine and day: "
            f"{sig(est.get('model_core_hours'))}). {esc(est.get('formula', ''))}.</p>"
        )
        if scale and est.get("model_core_hours"):
            parts.append(
                f'<p class="note"><strong>From this survey\'s own runs:</strong> its {_count(scale["runs"])} '
                f"simulations took {sig(scale['measured_hours'])} CPU-hours, {sig(scale['ratio'])} times the planner's "
                f"model of them ({sig(scale['model_hours'])}); at that ratio the "
                f"{esc(est.get('label', 'paper survey'))} needs about "
                f"{sig(float(est['model_core_hours']) * scale['ratio'])} core-hours in the stepping these runs used "
                "(an estimate: the model scales with N, steps and gravity pairs, not with how many runs clump).</p>"
            )
    else:
        parts.append('<p class="note">No survey was given to the study (<code>--survey</code>): no core-hours.</p>')
    parts.append(
        f'<p class="rests">{survey}; rests on: the study\'s own runs, {sig(float(data.get("wall_seconds", 0)) / 3600)} '
        "CPU-hours.</p>\n</section>"
    )
    return title, "\n".join(parts)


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


ACCRETION_HEADING = "Accretion outcome and steady state against each knob"


def accretion_outcome_section(analysis_paths: Sequence[str], config_json: str, label: str, reduced: bool) -> str:
    """The accretion outcome's and the steady state's c_total deviation from each knob's most accurate value, from
    the survey's own runs of the experiments that vary one numerical knob alone
    (ringsim.diagnostics.analysis.accretion_deviation,
    in ACCRETION_KNOBS' order); '' when it has none of them."""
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
    rows, runs, hours, included, missing = [], 0, 0.0, [], []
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
            marks = [mark for mark, on in flags if on]
            value = esc(row["value"]) + (f" <small>({', '.join(marks)})</small>" if marks else "")
            shift = row["begins_shift_km"]
            begins = f"{row['begins_km']:,.0f}" if math.isfinite(row["begins_km"]) else "none within the grid"
            rows.append(
                f'<tr><td class="label">{knob if k == 0 else ""}</td><td>{value}</td>'
                f'<td class="num">{sig(row["cpu_seconds_per_run"])}</td>'
                f'<td class="num">{sig(row["cost_ratio"])}</td>'
                f'<td class="num">{row["runs"]}</td><td class="num">{sig(row["outcome_deviation"], 2)}</td>'
                f'<td class="num">{sig(row["min_fisher_p"], 2)}</td>'
                f'<td class="num">{begins}</td>'
                f'<td class="num">{signed(shift) if math.isfinite(shift) else NOT_MEASURED}</td>'
                f'<td class="num">{_percent_with_error(row["c_total_deviation"], row["c_total_deviation_se"])}</td>'
                f'<td class="num">{sig(row["c_total_p"], 2)}</td></tr>'
            )
    if not rows:
        return ""
    survey = f'<span class="survey">{esc(label)}</span>' + (" (reduced: see the banner)" if reduced else "")
    steady_where = f"{float(steady_a_km):,.0f} km" if steady_a_km is not None else "the steady-state distance"
    table_caption = (
        "<strong>Accretion outcome and steady state against cost.</strong> The survey's own runs of the "
        "experiments that vary one numerical knob alone (Table 1's and one per knob of the study above), each value "
        "against the knob's most accurate one at the distances both ran: <em>outcome deviation</em> = the mean over "
        "the distances of |p − p<sub>most accurate</sub>|, p the fraction of seeds that accrete (method 1, 2-orbit "
        "survival; 0 = the same outcome everywhere, 1 = the opposite); <em>smallest Fisher p</em> = the smallest "
        "two-sided Fisher exact p-value of the two seed counts over the distances (below ~0.01 a real difference; "
        "with few seeds no difference can reach it); the shift of <em>accretion begins</em> against the most "
        f"accurate value; <em>c<sub>total</sub></em> at {steady_where}: the steady state's seed-mean velocity "
        "dispersion against the most accurate value's, relative, ± the standard error from the two seed means', and "
        "Welch's two-sided p-value of the difference; wall time of one run on one core, "
        f"the mean over the value's runs. Measured for the {survey}."
    )
    notes = (
        f'<p class="note">Not here: {", ".join(missing)} (no experiment of this configuration varies each alone with '
        "its most accurate value among its values; config/config.yaml has one for each).</p>\n"
        if missing
        else ""
    )
    notes += (
        "<p class=\"note\">The stepping scheme's rows rest on this survey's seeds alone; <code>ringsim validate-fast"
        "</code> also tests fast against paper mode on the steady state's observables (docs/performance.md).</p>\n"
    )
    return (
        '<section class="item" id="accuracy_accretion">\n'
        f"<h3>{ACCRETION_HEADING}</h3>\n"
        f'<div class="scroll"><table class="ringsim-table accuracy"><caption>{table_caption}</caption><thead><tr>'
        "<th>Knob</th><th>Value</th><th>Wall time [s per run]</th><th>Ratio</th><th>Runs</th>"
        "<th>Outcome deviation</th><th>Smallest Fisher p</th><th>Accretion begins [km]</th><th>Shift [km]</th>"
        f"<th>c<sub>total</sub> at {steady_where}</th><th>Welch p</th>"
        "</tr></thead><tbody>" + "".join(rows) + "</tbody></table></div>\n"
        f"{notes}"
        f'<p class="rests">{survey}; rests on: {runs} runs, {sig(hours)} CPU-hours (experiments '
        f"{', '.join(included)}).</p>\n</section>"
    )


def _percent_with_error(value: float, error: float) -> str:
    """'+1.2 % ± 0.8 %' for relative values, '0' for the reference itself, '–' where not measured."""
    if not (math.isfinite(value) and math.isfinite(error)):
        return NOT_MEASURED
    if value == 0.0 and error == 0.0:
        return "0"
    return f"{100.0 * value:+.1f} % ± {100.0 * error:.1f} %".replace("-", "−")


def _count(x: Any) -> str:
    try:
        return f"{int(x):,}"
    except (TypeError, ValueError):
        return "–"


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


def bootstrap_text(settings: Mapping[str, Any]) -> str:
    if not settings:
        return "–"
    return (
        f"{int(settings.get('samples', 0))} resamples of the seeds, {float(settings.get('confidence', 0)):.0%} "
        f"intervals, random seed {esc(settings.get('seed', '–'))}"
    )


def provenance_section(survey: Survey, config_json: str, info: Mapping[str, Any], built: str) -> str:
    names = list(survey.attrs)
    items = [
        ("Survey", f"{esc(info.get('label', ''))} (<code>{esc(info.get('survey', ''))}</code>)"),
        ("Reduced", esc(info.get("reduced") or "no: the paper's survey")),
        ("ringsim version", esc(", ".join(survey.distinct("ringsim_version")) or "unknown")),
        ("git commit", esc(", ".join(survey.distinct("git_commit")) or "unknown")),
        ("CPU", esc("; ".join(survey.distinct("cpu")) or "unknown")),
        ("Runs", esc(survey.total_text(names))),
        ("Bootstrap", bootstrap_text(info.get("bootstrap", {}))),
        ("Report built", esc(built)),
    ]
    dl = "".join(f"<dt>{k}</dt><dd>{v}</dd>" for k, v in items)
    described = any(survey.attrs[name].get("description") for name in names)
    rows = []
    for name in names:
        a = survey.attrs[name]
        values = survey.values[name]
        a_km = survey.a_km[name]
        where = f"{min(a_km):,}–{max(a_km):,}" if len(a_km) > 1 else f"{a_km[0]:,}" if a_km else "–"
        dim = str(a.get("dim", "") or "")
        varies = f"{esc(dim)}: {esc(', '.join(values))}" if dim else "–"
        rows.append(
            f'<tr><td class="label"><code>{esc(name)}</code></td>'
            + (f"<td>{esc(a.get('description', ''))}</td>" if described else "")
            + f'<td>{varies}</td><td class="num">{where}</td>'
            f'<td class="num">{int(a.get("n_runs", 0))}</td><td class="num">{sig(a.get("cpu_hours"))}</td></tr>'
        )
    table = (
        '<div class="scroll"><table class="ringsim-table experiments"><caption><strong>Experiments.</strong> '
        "Values, distances, runs and CPU-hours of each experiment (from its analysis).</caption><thead><tr>"
        "<th>Experiment</th>"
        + ("<th>Description</th>" if described else "")
        + "<th>Varies: values</th><th>a [km]</th><th>Runs</th><th>CPU-hours</th></tr></thead><tbody>"
        + "".join(rows)
        + "</tbody></table></div>"
    )
    config = compact_json(json.loads(config_json))
    return (
        f'<dl class="provenance">{dl}</dl>\n{table}\n<h3>The configuration</h3>\n'
        "<p class=\"note\">The survey's configuration as the workflow ran it, validated, with the schema's "
        f"defaults filled in (JSON).</p>\n<pre>{esc(config)}</pre>"
    )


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
    template_paths: Sequence[str],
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
        templates = [Path(p) for p in template_paths] + [REPO / "reports" / "template.html"]
        template_file = next((p for p in templates if p.is_file() and p.stat().st_size > 0), None)
        if template_file is None:
            raise FileNotFoundError(f"no report template in {', '.join(template_paths)}")
        survey = Survey(analyses, run_files)
        if not info:
            first = next(iter(survey.attrs.values()))
            info = json.loads(first["survey_json"])
        label, reduced_text = str(info.get("label", "")), str(info.get("reduced") or "")
        logger.info(
            "report of the %s: %d analyses, %d tables, %d figures; captions from %s, template %s",
            label,
            len(analyses),
            len(tables),
            len(figures),
            captions_dir,
            template_file,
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
        if missing:
            raise FileNotFoundError("the report needs " + ", ".join(missing))

        contents: list[tuple[str, str, list[tuple[str, str]]]] = []
        body: list[str] = []
        names = list(survey.attrs)
        built = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
        versions = ", ".join(survey.distinct("ringsim_version")) or "unknown"
        commits = ", ".join(survey.distinct("git_commit")) or "unknown"

        summary = (
            f"<p>Tables 1–4 and Figs. 1–13 of {esc(PAPER)}, regenerated by ringsim from the "
            f"<strong>{esc(label)}</strong>: {survey.total_text(names)}. The paper's published values stand "
            "beside ours, with the "
            "difference ours − paper; each item says what it rests on. The paper's values come from its text "
            "(reports/reference/); the rest of its Table 3 and all of its Table 4 are held out of our copy as an "
            "independent check.</p>"
        )
        contents.append(("summary", "Summary", []))
        body.append(f'<section id="summary">\n<h2>Summary</h2>\n{summary}\n</section>')

        entries = []
        parts = ['<section id="tables">\n<h2>Tables</h2>']
        for table, experiments in table_experiments.items():
            heading, html_text = table_section(
                table, table_files, captions_dir, survey, experiments, label, bool(reduced_text)
            )
            parts.append(html_text)
            entries.append((table, heading))
        if fidelity:
            if not onset_figure:
                raise FileNotFoundError("the paper-fidelity section needs its figure (onset_fraction.png)")
            heading, html_text = fidelity_section(
                fidelity,
                Path(onset_figure),
                Path(reference_csv or REPO / "reports" / "reference" / "table2.csv"),
                analyses,
                captions_dir,
                label,
                info.get("bootstrap", {}),
            )
            parts.append(html_text)
            entries.append(("table2_fidelity", heading))
        parts.append("</section>")
        body.append("\n".join(parts))
        contents.append(("tables", "Tables", entries))

        entries = []
        parts = ['<section id="figures">\n<h2>Figures</h2>']
        for figure, experiments in figure_experiments.items():
            heading, html_text = figure_section(
                figure, figure_files[figure], captions_dir, survey, experiments, label, bool(reduced_text)
            )
            parts.append(html_text)
            entries.append((figure, heading))
        if movie:
            parts.append(movie_section(Path(movie), captions_dir, label))
            entries.append(("movie", MOVIE_HEADING))
        parts.append("</section>")
        body.append("\n".join(parts))
        contents.append(("figures", "Figures", entries))

        body.append(
            f'<section id="costs">\n<h2>What each effect costs</h2>\n{bench_section(Path(bench), label)}\n</section>'
        )
        contents.append(("costs", "What each effect costs", []))
        if accuracy:
            if not accuracy_figure:
                raise FileNotFoundError("the accuracy-versus-cost section needs its figure (accuracy_cost.png)")
            heading, html_text = accuracy_section(
                Path(accuracy),
                Path(accuracy_figure),
                captions_dir,
                label,
                bool(reduced_text),
                measured_scale(config_json, run_files),
            )
            entries = [("accuracy_cost", heading)]
            accretion = accretion_outcome_section(analyses, config_json, label, bool(reduced_text))
            if accretion:
                entries.append(("accuracy_accretion", ACCRETION_HEADING))
            body.append(f'<section id="accuracy">\n<h2>Accuracy versus cost</h2>\n{html_text}\n{accretion}\n</section>')
            contents.append(("accuracy", "Accuracy versus cost", entries))
        body.append(
            '<section id="provenance">\n<h2>Configuration and provenance</h2>\n'
            f"{provenance_section(survey, config_json, info, built)}\n</section>"
        )
        contents.append(("provenance", "Configuration and provenance", []))

        toc = ["<nav><h2>Contents</h2><ol>"]
        for anchor, text, sub in contents:
            toc.append(f'<li><a href="#{anchor}">{text}</a>')
            if sub:
                toc.append("<ol>" + "".join(f'<li><a href="#{a}">{t}</a></li>' for a, t in sub) + "</ol>")
            toc.append("</li>")
        toc.append("</ol></nav>")

        banner = ""
        if reduced_text:
            banner = (
                f'<div class="banner"><strong>Reduced survey</strong> — {esc(reduced_text)}. Every number '
                "below comes from this reduced survey, not from a survey of the paper's size.</div>"
            )
        template = string.Template(template_file.read_text(encoding="utf-8"))
        page = template.substitute(
            title=esc(f"ringsim report: {label}"),
            heading=f"Gravitational accretion in Saturn's rings: {esc(label)}",
            subtitle=(
                f"A reproduction of {PAPER_SHORT} · ringsim {esc(versions)}, commit {esc(commits)} · built {esc(built)}"
            ),
            banner=banner,
            contents="\n".join(toc),
            body="\n".join(body),
            footer=(
                f"ringsim {esc(versions)} ({esc(commits)}) · {esc(label)} · {survey.total_text(names)} · "
                f"built {esc(built)}"
            ),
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
            [sm.input.template],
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
    parser.add_argument("--template", default=str(REPO / "reports" / "template.html"), help="the page skeleton")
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
        [args.template],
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

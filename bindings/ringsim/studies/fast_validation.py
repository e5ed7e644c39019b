"""Fast mode against paper mode on the same scenes: the statistical half of "equal physics".

For every distance and seed both modes run the same scene for the same orbits; the per-run means after the discarded
start of c_total, c_r, c_local, Q, impacts per orbit and ⟨H_q⟩ are compared between the modes with Welch's t-test
over the seeds (the runs of one seed diverge chaotically after a few impacts, so they are independent samples of
the same statistics). Fast mode passes where no observable's p-value is below `alpha`. For accreting distances the
numbers of seeds that accrete are compared by Fisher's exact test (with a few seeds, equal physics need not give
equal counts). Onsets deeper than two steps of their approach (the `deep_onsets` counter: a contact the gap test
would have missed) must not be more frequent in fast mode than in paper mode, where the forces of a pair's other
contacts in an aggregate with soft springs can make one now and then. Fast mode's runs are audited (unless
``--no-audit``): after every RK4 step of a fast step the pairs its gap test let go are checked at the free
particles' exact positions, and at the step's end every overlapping pair against the neighbour list (Simulation.audit);
one that overlaps in a step that was not redone is a missed contact; there must be none.

``--fast-set KEY=VALUE`` sets a scene key in the fast-mode runs only, so that fast mode with cheaper settings (plain
RK4 contacts, mixed-precision gravity) is held against paper mode's reference ones. The deep-onset comparison then
compares the settings too: plain RK4 commits an onset at the end of the step its touch falls in and counts about
ten times as many deep ones as the split, in either mode (docs/performance.md).

Run it as ``ringsim validate-fast`` or ``python -m ringsim.studies.fast_validation`` (``--help`` for the settings);
``--jobs N``
runs N at once, one process each. With ``--work-dir`` every run's summary is kept there as it finishes, named by a
hash of its scene and settings: a second call with the same build reuses them, so an interrupted validation resumes,
and calls over disjoint distances (on other machines) followed by one over all of them give the whole table.
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import math
import os
import sys
import tempfile
import time
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats

from ringsim.diagnostics.analysis import run_summary
from ringsim.provenance import cpu_model, software
from ringsim.run.runner import RunSettings, run
from ringsim.scene import Scene, overrides

OBSERVABLES = ("c_total", "c_r", "c_local", "toomre_q", "impact_rate", "mean_H_q")
MODES = ("paper", "fast")


def _kept_summaries(scene: Scene, settings: RunSettings, work_dir: Path) -> dict[str, Any]:
    """_summaries, kept in work_dir under a name that only the same scene, settings and build give."""
    key = json.dumps(
        {"scene": scene.as_dict(), "settings": dataclasses.asdict(settings), "software": software()}, sort_keys=True
    )
    digest = hashlib.sha256(key.encode()).hexdigest()[:16]
    path = work_dir / f"{scene.stepping}-{scene.a_km:g}-seed{scene.seed}-{digest}.json"
    if path.exists():
        return json.loads(path.read_text(encoding="utf-8"))
    summary = _summaries(scene, settings, work_dir)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    tmp.write_text(json.dumps(summary), encoding="utf-8")
    os.replace(tmp, path)
    return summary


def _summaries(scene: Scene, settings: RunSettings, workdir: Path) -> dict[str, Any]:
    start = time.perf_counter()
    path = run(scene, workdir / f"{scene.stepping}-{scene.a_km:g}-{scene.seed}.nc", settings, force=True)
    wall = time.perf_counter() - start
    import xarray as xr

    with xr.open_dataset(path) as ds:
        summary = run_summary(ds, q_h=5.0)
        audited = ("let_go_touches", "missed_contacts") if settings.audit and scene.stepping == "fast" else ()
        counters = {k: float(ds.attrs[f"counter_{k}"]) for k in ("deep_onsets", "fast_redos", *audited)}
    path.unlink()
    out: dict[str, float | bool | None] = {name: float(summary[name]) for name in OBSERVABLES}
    accreted = float(summary["accreted_2"])
    out["accreted"] = None if math.isnan(accreted) else bool(accreted)  # None: a window too short to decide it
    out["wall_seconds"] = wall
    out.update(counters)
    return out


def _count(outcomes: Iterable[bool | None]) -> int | None:
    """Seeds that accrete; None where a run could not decide (not measured)."""
    kept = list(outcomes)
    return None if any(o is None for o in kept) else sum(bool(o) for o in kept)


def welch(paper: Sequence[float], fast: Sequence[float]) -> dict[str, float]:
    """Difference of the means, its standard error and Welch's two-sided p-value."""
    a, b = np.asarray(paper, float), np.asarray(fast, float)
    se = math.sqrt(a.var(ddof=1) / a.size + b.var(ddof=1) / b.size)
    diff = float(b.mean() - a.mean())
    if se == 0.0:
        return {"difference": diff, "standard_error": 0.0, "p_value": 1.0 if diff == 0.0 else 0.0}
    p = float(stats.ttest_ind(a, b, equal_var=False).pvalue)
    return {"difference": diff, "standard_error": se, "p_value": p}


def fisher(paper_accreting: int, fast_accreting: int, seeds: int) -> float:
    """Fisher's exact two-sided p-value that both modes accrete with the same probability, from the counts of
    accreting seeds out of `seeds` each (equal counts give 1)."""
    table = [[paper_accreting, seeds - paper_accreting], [fast_accreting, seeds - fast_accreting]]
    return float(stats.fisher_exact(table).pvalue)


def more_often(fast_count: float, paper_count: float) -> float:
    """One-sided p-value that fast mode has deep onsets more often than paper mode over the same runs: given their
    total, fast mode's count is binomial with p = 1/2 under equal rates (none in either gives 1)."""
    total = int(fast_count + paper_count)
    if total == 0:
        return 1.0
    return float(stats.binomtest(int(fast_count), total, 0.5, alternative="greater").pvalue)


def compare(
    base: Scene,
    distances: Sequence[float],
    seeds: Sequence[int],
    settings: RunSettings,
    alpha: float = 0.01,
    accretion_distances: Sequence[float] = (),
    work_dir: Path | None = None,
    fast_overrides: Mapping[str, Any] | None = None,
    jobs: int = 1,
) -> dict[str, Any]:
    """Both modes at every distance and seed; statistics per observable, accretion counts, costs, verdict.
    work_dir: where run summaries are kept and reused (see the module's doc); None: a temporary directory.
    fast_overrides: scene keys set in the fast-mode runs only (cheaper settings, e.g. {"integrator": "rk4"}), so
    that fast mode with them is compared with paper mode's reference settings.
    jobs: runs at once, each in its own process (the result is the same; the seconds per run are then those of a
    shared machine)."""
    fast_overrides = dict(fast_overrides or {})
    if not seeds or len(seeds) < 2:
        raise ValueError(f"seeds {list(seeds)!r} are not allowed: need at least 2 for a standard error")
    if not 0 < alpha < 1:
        raise ValueError(f"alpha = {alpha!r} is not allowed: must be in (0, 1)")
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"jobs = {jobs!r} is not allowed: must be a whole number >= 1")
    settings.validate()
    discard = settings.discard_for(base)
    if settings.orbits <= discard:
        raise ValueError(
            f"run setting 'orbits' = {settings.orbits:g} is not allowed with discard = {discard:g}: the observables "
            "are means after the discarded start, so orbits must exceed discard"
        )
    if accretion_distances:
        settings.require_accretion_window(base)  # the accretion counts are what those distances compare
    for a_km in (*distances, *accretion_distances):
        base.with_values({"a_km": a_km}).validate()
        base.with_values({"a_km": a_km, **fast_overrides}).validate()
    extra: dict[str, Mapping[str, Any]] = {"paper": {}, "fast": fast_overrides}
    planned = [
        (f"{a_km:g}", mode, seed, base.with_values({"a_km": a_km, "seed": seed, "stepping": mode, **extra[mode]}))
        for a_km in (*distances, *accretion_distances)
        for seed in seeds
        for mode in MODES
    ]
    summaries: dict[tuple[str, str, int], dict[str, Any]] = {}
    with tempfile.TemporaryDirectory(prefix="ringsim-validate-") as tmp:
        kept = Path(tmp) if work_dir is None else work_dir
        kept.mkdir(parents=True, exist_ok=True)

        def done(key: str, mode: str, seed: int, summary: dict[str, Any]) -> None:
            summaries[(key, mode, seed)] = summary
            print(f"validate: a = {key} km seed {seed} {mode} done", file=sys.stderr, flush=True)

        if jobs == 1:
            for key, mode, seed, scene in planned:
                done(key, mode, seed, _kept_summaries(scene, settings, kept))
        else:
            import concurrent.futures
            import multiprocessing

            context = multiprocessing.get_context("spawn")  # a fresh interpreter: nothing inherited mid-run
            with concurrent.futures.ProcessPoolExecutor(max_workers=jobs, mp_context=context) as pool:
                futures = {pool.submit(_kept_summaries, scene, settings, kept): (k, m, s) for k, m, s, scene in planned}
                for future in concurrent.futures.as_completed(futures):
                    done(*futures[future], future.result())
    # in the planned order, whichever run finished first
    runs: dict[str, dict[str, list[dict[str, Any]]]] = {}
    for key, mode, seed, _ in planned:
        runs.setdefault(key, {m: [] for m in MODES})[mode].append(summaries[(key, mode, seed)])
    verdict = True
    table: dict[str, Any] = {}
    for key, by_mode in runs.items():
        row: dict[str, Any] = {
            "accreting_seeds": {mode: _count(r["accreted"] for r in by_mode[mode]) for mode in MODES},
            "seconds_per_run": {mode: float(np.median([r["wall_seconds"] for r in by_mode[mode]])) for mode in MODES},
            "deep_onsets": {mode: float(sum(r.get("deep_onsets", 0.0) for r in by_mode[mode])) for mode in MODES},
        }
        if settings.audit:
            row["missed_contacts"] = float(sum(r["missed_contacts"] for r in by_mode["fast"]))
            row["let_go_touches"] = float(sum(r["let_go_touches"] for r in by_mode["fast"]))
            verdict &= row["missed_contacts"] == 0
        if float(key) in [float(d) for d in distances]:
            row["observables"] = {
                name: {
                    "paper_mean": float(np.mean([r[name] for r in by_mode["paper"]])),
                    "fast_mean": float(np.mean([r[name] for r in by_mode["fast"]])),
                    **welch([r[name] for r in by_mode["paper"]], [r[name] for r in by_mode["fast"]]),
                }
                for name in OBSERVABLES
            }
            row["equal"] = all(o["p_value"] >= alpha for o in row["observables"].values())
            verdict &= row["equal"]
        else:
            row["accretion_p_value"] = fisher(
                row["accreting_seeds"]["paper"], row["accreting_seeds"]["fast"], len(seeds)
            )
            row["equal"] = row["accretion_p_value"] >= alpha
            verdict &= row["equal"]
        row["deep_onset_p_value"] = more_often(row["deep_onsets"]["fast"], row["deep_onsets"]["paper"])
        verdict &= row["deep_onset_p_value"] >= alpha
        table[key] = row
    return {
        "cpu": cpu_model(),
        "software": software(),
        "scene": base.as_dict(),
        "fast_overrides": fast_overrides,
        "orbits": settings.orbits,
        "discard": settings.discard_for(base),
        "seeds": list(seeds),
        "alpha": alpha,
        "distances": table,
        "runs": runs,
        "jobs": jobs,
        "equal": verdict,
    }


def format_table(result: dict[str, Any]) -> str:
    extra = ", ".join(f"{k}={v}" for k, v in result.get("fast_overrides", {}).items())
    lines = [
        f"fast{f' ({extra})' if extra else ''} against paper mode: {len(result['seeds'])} seeds x "
        f"{result['orbits']:g} orbits "
        f"(discard {result['discard']:g}), Welch p >= {result['alpha']:g} required; CPU: {result['cpu']}"
        + (f"; {result['jobs']} runs at once (s/run on a shared machine)" if result.get("jobs", 1) > 1 else ""),
        f"{'a_km':>7s} {'observable':12s} {'paper':>11s} {'fast':>11s} {'diff/se':>8s} {'p':>6s}",
    ]
    for key, row in result["distances"].items():
        for name, o in row.get("observables", {}).items():
            ratio = o["difference"] / o["standard_error"] if o["standard_error"] else 0.0
            lines.append(
                f"{key:>7s} {name:12s} {o['paper_mean']:11.4g} {o['fast_mean']:11.4g} {ratio:8.2f} {o['p_value']:6.3f}"
            )
        acc, cost = row["accreting_seeds"], row["seconds_per_run"]
        fisher_p = f" (Fisher p {row['accretion_p_value']:.2f})" if "accretion_p_value" in row else ""
        seeds = (
            f"paper {acc['paper']}, fast {acc['fast']}"
            if acc["paper"] is not None and acc["fast"] is not None
            else "not measured (orbits < discard + 2)"
        )
        lines.append(
            f"{key:>7s} accreting seeds {seeds}{fisher_p}; "
            f"s/run paper {cost['paper']:.1f}, "
            f"fast {cost['fast']:.1f}{' audited' if 'missed_contacts' in row else ''} "
            f"({cost['paper'] / cost['fast']:.1f}x); "
            f"deep onsets paper {row['deep_onsets']['paper']:g}, fast {row['deep_onsets']['fast']:g} "
            f"(p {row['deep_onset_p_value']:.2f})"
        )
        if "missed_contacts" in row:
            lines.append(
                f"{key:>7s} audit of fast mode: missed contacts {row['missed_contacts']:g}; pairs let go met at a "
                f"fast step's end, the step redone: {row['let_go_touches'] - row['missed_contacts']:g}"
            )
    lines.append(f"equal physics: {'yes' if result['equal'] else 'NO'}")
    return "\n".join(lines)


def _numbers(text: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise ValueError(f"{text!r} is not allowed: comma-separated numbers, e.g. 120000,130000") from None


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="ringsim validate-fast", description=__doc__.split("\n\n")[0])
    parser.add_argument("--distances", default="120000,130000", help="km, observables compared (default %(default)s)")
    parser.add_argument("--accretion-distances", default="", help="km, accretion counts compared (e.g. 140000,146000)")
    parser.add_argument("--seeds", type=int, default=5, help="seeds 0..S-1 (default %(default)s)")
    parser.add_argument("--orbits", type=float, default=20.0, help="orbits per run (default %(default)s)")
    parser.add_argument("--discard", type=float, default=5.0, help="orbits discarded (default %(default)s)")
    parser.add_argument("--alpha", type=float, default=0.01, help="significance level (default %(default)s)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="scene override")
    parser.add_argument(
        "--fast-set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="scene override for the fast-mode runs only (e.g. integrator=rk4): cheaper settings against paper mode",
    )
    parser.add_argument(
        "--max-overlap",
        type=float,
        default=RunSettings.max_overlap,
        help="overlap / (r_i + r_j) that stops a run as unstable (default %(default)s)",
    )
    parser.add_argument(
        "--no-audit",
        action="store_true",
        help="skip the audit of fast mode's gap test (every RK4 step of a fast step checked for missed contacts)",
    )
    parser.add_argument("--json", type=Path, help="write the result here")
    parser.add_argument("--work-dir", type=Path, help="keep and reuse each run's summary here (resumable)")
    parser.add_argument("--jobs", type=int, default=1, help="runs at once, one process each (default %(default)s)")
    args = parser.parse_args(argv)
    try:
        base = Scene.standard().with_values(overrides(args.set))
        settings = RunSettings(
            orbits=args.orbits,
            discard=args.discard,
            snapshot_every=args.orbits,
            checkpoint_every=0,
            max_overlap=args.max_overlap,
            audit=not args.no_audit,
        )
        result = compare(
            base,
            _numbers(args.distances),
            list(range(args.seeds)),
            settings,
            alpha=args.alpha,
            accretion_distances=_numbers(args.accretion_distances),
            work_dir=args.work_dir,
            fast_overrides=overrides(args.fast_set),
            jobs=args.jobs,
        )
    except ValueError as err:
        print(f"ringsim validate-fast: {err}", file=sys.stderr)
        return 2
    print(format_table(result))
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=1), encoding="utf-8")
    return 0 if result["equal"] else 1


if __name__ == "__main__":
    sys.exit(main())

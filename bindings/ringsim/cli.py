"""Command line: ``ringsim run`` runs one scene to one netCDF file; ``ringsim simulate`` runs one scene and prints
its derived quantities and cost; ``ringsim bench`` measures what each effect costs, and ``ringsim bench --study
accuracy`` the accuracy against the cost of every numerical knob."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from ringsim.provenance import cpu_model
from ringsim.run.files import check_output, read_yaml
from ringsim.run.runner import RunSettings
from ringsim.scene import Scene, overrides

PRESETS: dict[str, Callable[[], Scene]] = {"standard": Scene.standard}
RUN_DEFAULTS = RunSettings()


def load_scene(name: str, assignments: Sequence[str], seed: int | None = None) -> Scene:
    """A preset by name or a YAML scene file, then the --set overrides and the seed."""
    if name in PRESETS:
        scene = PRESETS[name]()
    elif Path(name).suffix in (".yaml", ".yml") or Path(name).exists():
        data = read_yaml(name, "scene file")
        try:
            scene = Scene.from_dict(data)
        except ValueError as err:
            raise ValueError(f"scene file {name}: {err}") from err
    else:
        raise ValueError(f"unknown scene {name!r}: give a preset ({', '.join(PRESETS)}) or a .yaml scene file")
    values = overrides(assignments)
    if seed is not None:
        values["seed"] = seed
    return scene.with_values(values)


def simulate(args: argparse.Namespace) -> int:
    from ringsim.run.runner import RunError, check_overlap
    from ringsim.simulation import Simulation

    scene = load_scene(args.scene, args.set, args.seed)
    derived = scene.derived  # validates before any work
    # the same rules as `ringsim run`: the run length and the overlap bound, checked as often as run samples
    checks = RunSettings(orbits=args.orbits, max_overlap=args.max_overlap)
    checks.validate()
    print(
        f"ringsim simulate: a = {scene.a_km:g} km, N = {scene.n_particles}, seed {scene.seed}, {args.orbits:g} orbits"
    )
    units = {
        "Omega": "s^-1",
        "period": "s",
        "L": "m",
        "Sigma": "kg m^-2",
        "lambda_cr": "m",
        "v_esc": "m s^-1",
        "D_clump": "m",
        "omega0": "s^-1",
        "impact_duration": "s",
        "dt": "s",
        "c_init": "m s^-1",
    }
    for key, value in derived.items():
        print(f"  {key:18s} {value:.6g} {units.get(key, '')}")
    sim = Simulation(scene)
    steps = round(args.orbits * derived["period"] / derived["dt"])
    chunk = max(1, round(checks.sample_every * derived["period"] / derived["dt"]))
    try:
        for start in range(0, steps, chunk):
            sim.advance(min(chunk, steps - start))
            check_overlap(sim, checks.max_overlap)
    except (RunError, RuntimeError) as err:  # RuntimeError: the core's non-finite-state error
        print(f"ringsim simulate: stopped at t = {sim.orbits:.4f} orbits: {err}", file=sys.stderr)
        return 1
    c = sim.counters
    per_orbit = c["wall_seconds"] / args.orbits if args.orbits > 0 else float("nan")
    print(f"  wall time          {c['wall_seconds']:.3f} s ({per_orbit:.3f} s per orbit, CPU: {cpu_model()})")
    per_particle = 2.0 / scene.n_particles / max(args.orbits, 1e-300)  # both particles of a pair count (Table 3)
    print(f"  impacts            {c['impacts']} ({c['impacts'] * per_particle:.2f} per particle per orbit)")
    print(f"  contact onsets     {c['contacts']} ({c['contacts'] * per_particle:.2f} per particle per orbit)")
    print(f"  max overlap        {c['max_overlap']:.4f} of r_i + r_j")
    print(f"  steps              {c['steps']} (onset splits {c['onset_splits']})")
    pairs = f"contacts {c['contact_pair_evaluations']}, gravity {c['gravity_pair_evaluations']}"
    print(f"  pair evaluations   {pairs}")
    return 0


def run_command(args: argparse.Namespace) -> int:
    from ringsim.run.runner import Progress, RunError, run

    scene = load_scene(args.scene, args.set, args.seed)
    settings = RunSettings(
        orbits=args.orbits,
        sample_every=args.sample_every,
        snapshot_every=args.snapshot_every,
        checkpoint_every=args.checkpoint_every,
        discard=args.discard,
        n_min=args.n_min,
        link_fraction=args.link_fraction,
        max_overlap=args.max_overlap,
        audit=args.audit,
        stop_when_accreted=args.stop_when_accreted,
    )
    try:
        path = run(scene, args.output, settings, force=args.force, resume=args.resume, progress=Progress(args.orbits))
    except RunError as err:
        print(f"ringsim run: failed, no output written: {err}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("ringsim run: interrupted; continue with --resume from the last checkpoint", file=sys.stderr)
        return 130
    print(f"ringsim run: wrote {path}")
    return 0


def _float_list(text: str, what: str) -> tuple[float, ...]:
    try:
        return tuple(float(part) for part in text.split(",") if part.strip())
    except ValueError:
        raise ValueError(f"{what} {text!r} is not allowed: comma-separated numbers, e.g. 2e-4,1e-3,5e-3") from None


def bench(args: argparse.Namespace) -> int:
    from ringsim.studies import effect_costs as benchmarks

    if args.json is not None:
        check_output(args.json, "--json")
    try:
        Scene.standard(a_km=args.a_km).validate()
    except ValueError as err:
        raise ValueError(f"--a-km {args.a_km:g}: {err}") from err

    if args.study == "speed":
        from ringsim.studies.speed import SpeedSettings, format_speed_table, speed_study

        if any(v is not None for v in (args.size, args.samples, args.speeds, args.knobs, args.survey)):
            raise ValueError("--size, --samples, --speeds, --knobs and --survey belong to --study accuracy")
        speed = SpeedSettings()
        if args.orbits is not None:
            speed.timed_orbits = args.orbits
        if args.repeats is not None:
            speed.repeats = args.repeats
        results = speed_study(speed)
        table = format_speed_table(results)
    elif args.study == "effects":
        accuracy_only = [
            flag
            for flag, value in (
                ("--size/--quick/--full", args.size),
                ("--samples", args.samples),
                ("--speeds", args.speeds),
                ("--energy-orbits", args.energy_orbits),
                ("--aggregate-orbits", args.aggregate_orbits),
                ("--knobs", args.knobs),
                ("--survey", args.survey),
            )
            if value is not None
        ]
        if accuracy_only:
            raise ValueError(f"{', '.join(accuracy_only)} belong to --study accuracy, not to the effect costs")
        results = benchmarks.effect_costs(
            a_km=args.a_km,
            orbits=0.2 if args.orbits is None else args.orbits,
            repeats=3 if args.repeats is None else args.repeats,
        )
        table = benchmarks.format_table(results)
    else:
        settings = benchmarks.settings_for(
            args.size or "quick",
            a_km=args.a_km,
            orbits=args.orbits,
            repeats=args.repeats,
            samples=args.samples,
            speeds=None if args.speeds is None else _float_list(args.speeds, "--speeds"),
            energy_orbits=args.energy_orbits,
            aggregate_orbits=args.aggregate_orbits,
            knobs=None if args.knobs is None else tuple(k.strip() for k in args.knobs.split(",") if k.strip()),
        )
        plan = None
        if args.survey:
            from ringsim.survey.plan import ConfigError, load

            schema = Path(args.schema) if args.schema else Path(args.survey).parent / "schema.yaml"
            try:
                plan = load(args.survey, schema)
            except ConfigError as err:
                raise ValueError(f"--survey {args.survey}: {err}") from err
        elif args.schema:
            raise ValueError("--schema needs --survey (the configuration whose core-hours to estimate)")
        print(
            f"ringsim bench: accuracy against cost, {settings.size} size, knobs {', '.join(settings.knobs)}",
            file=sys.stderr,
            flush=True,
        )
        results = benchmarks.accuracy_cost(
            settings, plan, progress=lambda text: print(f"  {text}", file=sys.stderr, flush=True)
        )
        table = benchmarks.format_accuracy_table(results)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(results, f, indent=2)
    print(table)
    return 0


def refine_plan(args: argparse.Namespace) -> int:
    """Runs of each Table 2 row's adaptive plan against the fixed grid (ringsim.survey.refine.row_plans)."""
    import csv

    from ringsim.diagnostics import onsets
    from ringsim.survey import plan as survey
    from ringsim.survey import refine

    schema = Path(args.schema) if args.schema else Path(args.config).resolve().parent / "schema.yaml"
    try:
        refined, fixed = survey.load(args.config, schema), survey.load(args.fixed, schema)
    except survey.ConfigError as err:
        raise ValueError(str(err)) from err
    reference_path = Path(args.reference)
    with open(reference_path, encoding="utf-8", newline="") as f:
        reference = list(csv.DictReader(f))
    measured = onsets.read_csv(args.measured) if args.measured else None
    rows = refine.row_plans(refined, fixed, reference, measured)
    print(f"{'row':24s} {'paper begins-continuous':>24s} {'fixed runs':>10s} {'adaptive':>9s} {'ratio':>6s}", end="")
    print(f" {'core-h':>7s}" if measured else "")
    for r in rows:
        span = f"{r['begins_km']:,.0f}-{r['continuous_km']:,.0f}"
        if r["shares_runs_of"]:
            print(f"{r['row']:24s} {span:>24s}   the runs of {r['shares_runs_of']}")
            continue
        line = f"{r['row']:24s} {span:>24s} {r['fixed_runs']:10d} {r['adaptive_runs']:9d} {r['ratio']:6.2f}"
        print(line + (f" {r['core_hours']:7.2f}" if measured else ""))
    own = [r for r in rows if not r["shares_runs_of"]]
    fixed_runs, adaptive_runs = sum(r["fixed_runs"] for r in own), sum(r["adaptive_runs"] for r in own)
    print(f"{'all rows':24s} {'':24s} {fixed_runs:10d} {adaptive_runs:9d} {fixed_runs / adaptive_runs:6.2f}", end="")
    print(f" {sum(r['core_hours'] for r in own):7.1f}" if measured else "")
    if measured:
        print(
            f"core-hours from {args.measured}'s mean cost per run scaled to each row by the planner's cost model: "
            "an estimate (a row's outcomes change its cost)"
        )
        standard = next((r for r in rows if r["row"] == "standard"), None)
        runs = measured.select("standard", "all")
        if standard is not None and runs:
            value = fixed.experiments["standard"].value("all")
            grid = value.a_km
            orbits = fixed.source("standard", value, grid[0], 1).settings.orbits
            seeds = fixed.experiments["standard"].seeds
            done = sum(r["wall_seconds"] for r in runs) / 3600
            print(
                f"standard row measured: {len(runs)} runs, {done:.2f} core-hours; the fixed grid of {args.fixed} "
                f"({len(grid)} distances x {seeds} seeds, full {orbits:g}-orbit runs) estimated from them:"
            )
            low = onsets.fixed_grid_core_hours(runs, grid, seeds, orbits)
            print(
                f"  stopped runs extrapolated to {orbits:g} orbits (errs low): {low:.1f} core-hours ({low / done:.1f}x)"
            )
            if args.full_run:
                import xarray as xr

                with xr.open_dataset(args.full_run) as ds:
                    full, ran = float(ds.attrs["wall_seconds"]), float(ds["time"].values[-1])
                if ran < orbits:
                    raise ValueError(f"--full-run {args.full_run} ran {ran:g} orbits, not the fixed grid's {orbits:g}")
                est = onsets.fixed_grid_core_hours(runs, grid, seeds, orbits, full)
                print(
                    f"  each accreting run at {args.full_run}'s {full:.0f} s: {est:.1f} core-hours ({est / done:.1f}x)"
                )
    return 0


def onsets_command(args: argparse.Namespace) -> int:
    """A committed onset table's accretion distances, fractions per distance and cost (ringsim.diagnostics.onsets)."""
    from ringsim.diagnostics import onsets

    table = onsets.read_csv(args.file)
    print(" · ".join(f"{k}: {v}" for k, v in table.provenance.items()))
    for experiment, value in table.values():
        runs = table.select(experiment, value)
        d = onsets.distances(runs, args.samples, args.confidence, args.seed)
        print(f"{experiment} {value}: {len(runs)} runs, {sum(r['wall_seconds'] for r in runs) / 3600:.2f} core-hours")
        for kind in ("begins", "continuous"):
            lo, hi = d.get(f"{kind}_lo", float("nan")), d.get(f"{kind}_hi", float("nan"))
            print(f"  {kind:10s} {d[kind]:9,.0f} km  [{lo:,.0f}, {hi:,.0f}] ({args.confidence:.0%} bootstrap)")
        print(
            f"  {'a_km':>8s} {'seeds':>5s} {'accrete':>7s} {'fraction':>8s}  Wilson {args.confidence:.0%}  T_acc median"
        )
        for f in onsets.fractions(runs, args.confidence):
            t_acc = sorted(r["T_acc"] for r in runs if r["a_km"] == f["a_km"] and r["accreted"])
            median = f"{t_acc[len(t_acc) // 2]:.1f}" if t_acc else "-"
            print(
                f"  {f['a_km']:8d} {f['seeds']:5d} {f['accreting']:7d} {f['fraction']:8.2f}  "
                f"[{f['lo']:.2f}, {f['hi']:.2f}]  {median}"
            )
    return 0


def summary_command(args: argparse.Namespace) -> int:
    """Run files' per-run scalars as CSV (ringsim.diagnostics.analysis.run_summary), with the scene parameters
    that tell them apart; with --by-size, one row per size bin and per pair of bins of a size distribution (Table 4's
    layout) instead."""
    import csv

    from ringsim import parameters
    from ringsim.diagnostics.analysis import PAIR_SCALARS, RUN_SCALARS, SIZE_SCALARS, run_summary
    from ringsim.run.files import check_version, open_run

    runs = []
    for path in args.run_files:
        ds = open_run(path)
        check_version(ds, path)
        scene = {name: ds.attrs.get("scene_" + name.replace(".", "_"), "") for name in parameters.names()}
        summary = run_summary(ds, args.q_h)
        if args.by_size and "n_by_size" not in summary:
            raise ValueError(f"--by-size: {path} is not a run of a size distribution (sizes.law = power_law)")
        runs.append((path, scene, summary))
    varied = [name for name in parameters.names() if len({str(r[1][name]) for r in runs}) > 1]
    shown = ["a_km", "seed", *(name for name in varied if name not in ("a_km", "seed"))]
    if args.by_size:
        columns = ["bin", "other_bin", *SIZE_SCALARS, *PAIR_SCALARS]
        rows = []
        for path, scene, summary in runs:
            k = len(summary["n_by_size"])
            for a in range(k):
                values = [summary[name][a] for name in SIZE_SCALARS] + [""] * len(PAIR_SCALARS)
                rows.append([path, *(scene[name] for name in shown), a, "", *values])
                for b in range(k):
                    values = [""] * len(SIZE_SCALARS) + [summary[name][a, b] for name in PAIR_SCALARS]
                    rows.append([path, *(scene[name] for name in shown), a, b, *values])
    else:
        columns = list(RUN_SCALARS)
        rows = [
            [path, *(scene[name] for name in shown), *(summary[key] for key in RUN_SCALARS)]
            for path, scene, summary in runs
        ]
    out = open(args.output, "w", newline="", encoding="utf-8") if args.output else sys.stdout
    try:
        writer = csv.writer(out)
        writer.writerow(["file", *shown, *columns])
        for row in rows:
            writer.writerow([f"{v:.6g}" if isinstance(v, float) else v for v in row])
    finally:
        if out is not sys.stdout:
            out.close()
    return 0


def animate_command(args: argparse.Namespace) -> int:
    """A run file's snapshots as a movie (ringsim.run.animate)."""
    from ringsim.run import animate

    if Path(args.output).exists() and not args.force:
        raise ValueError(f"-o {args.output} exists: add --force to overwrite it")
    drawn = animate.animate(args.run_file, args.output, fps=args.fps, size_px=args.size)
    print(f"{args.output}: {drawn['frames']} frames, t = {drawn['times'][0]:g}-{drawn['times'][-1]:g} orbits")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="ringsim", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    def scene_arguments(p: argparse.ArgumentParser) -> None:
        p.add_argument("--scene", default="standard", help="a preset (standard) or a YAML scene file")
        p.add_argument(
            "--set",
            action="append",
            default=[],
            metavar="KEY=VALUE",
            help="override a scene parameter, dotted for groups: a_km=140000, friction.k_f=0.1",
        )
        p.add_argument("--seed", type=int, help="random seed of the initial conditions")

    r = sub.add_parser("run", help="run one scene to one netCDF file, with checkpoints")
    scene_arguments(r)
    r.add_argument(
        "--orbits", type=float, default=RUN_DEFAULTS.orbits, help="orbital periods to simulate (default %(default)g)"
    )
    r.add_argument("-o", "--output", required=True, help="the netCDF file to write")
    r.add_argument("--force", action="store_true", help="overwrite an existing output")
    r.add_argument("--resume", action="store_true", help="continue from the checkpoint beside the output")
    r.add_argument(
        "--checkpoint-every",
        type=float,
        default=RUN_DEFAULTS.checkpoint_every,
        help="orbits between checkpoints, 0: none",
    )
    r.add_argument(
        "--sample-every", type=float, default=RUN_DEFAULTS.sample_every, help="orbits between diagnostics samples"
    )
    r.add_argument(
        "--snapshot-every", type=float, default=RUN_DEFAULTS.snapshot_every, help="orbits between particle snapshots"
    )
    r.add_argument("--discard", type=float, help="orbits the accretion analysis discards (default 10; 16 if tau<=0.1)")
    r.add_argument("--n-min", type=int, default=RUN_DEFAULTS.n_min, help="members of a clump (default %(default)d)")
    r.add_argument(
        "--link-fraction", type=float, default=RUN_DEFAULTS.link_fraction, help="clump link: gap < this × (r_i + r_j)"
    )
    r.add_argument(
        "--max-overlap",
        type=float,
        default=RUN_DEFAULTS.max_overlap,
        help="stop when an overlap exceeds this × (r_i + r_j)",
    )
    r.add_argument("--audit", action="store_true", help="fast mode: count the contacts its gap test missed")
    r.add_argument(
        "--stop-when-accreted",
        action="store_true",
        help="end the run once its accretion is confirmed (onset results kept; whole-run measures not measured)",
    )
    r.set_defaults(run=run_command)
    p = sub.add_parser("simulate", help="run a scene in memory and print its derived quantities and cost")
    scene_arguments(p)
    p.add_argument("--orbits", type=float, default=1.0, help="orbital periods to simulate (default 1)")
    p.add_argument(
        "--max-overlap",
        type=float,
        default=RUN_DEFAULTS.max_overlap,
        help="stop when an overlap exceeds this × (r_i + r_j)",
    )
    p.set_defaults(run=simulate)
    b = sub.add_parser(
        "bench",
        help="cost of each effect (gravity, friction/spins, restitution law, sizes, stepping), or with --study "
        "accuracy the accuracy against the cost of every numerical knob",
    )
    b.add_argument(
        "--study",
        choices=("effects", "accuracy", "speed"),
        default="effects",
        help="effects: what each effect costs (default); accuracy: error against cost of each numerical knob; "
        "speed: fast against paper mode on the scenes of fast mode's targets, and peak memory",
    )
    b.add_argument("--a-km", type=float, default=130_000.0, help="distance of the standard scene, km")
    b.add_argument("--orbits", type=float, help="orbits per timed run (default 0.2; accuracy: the size's)")
    b.add_argument("--repeats", type=int, help="timed runs per variant, the median is reported (default 3)")
    size = b.add_mutually_exclusive_group()
    size.add_argument("--size", choices=("smoke", "quick", "full"), help="accuracy study size (default quick)")
    size.add_argument("--quick", dest="size", action="store_const", const="quick", help="--size quick (~3 min)")
    size.add_argument("--full", dest="size", action="store_const", const="full", help="--size full")
    b.add_argument("--samples", type=int, help="accuracy: c_total samples per timed run")
    b.add_argument("--speeds", help="accuracy: two-body impact speeds in m/s, comma-separated (e.g. 2e-4,1e-3)")
    b.add_argument("--energy-orbits", type=float, help="accuracy: orbits of the contact-free cluster's energy run")
    b.add_argument("--aggregate-orbits", type=float, help="accuracy: orbits of the prepared aggregate's run")
    b.add_argument("--knobs", help="accuracy: comma-separated knobs to study (default all; an unknown name lists them)")
    b.add_argument("--survey", help="accuracy: a survey configuration whose core-hours to estimate from the costs")
    b.add_argument("--schema", help="the schema of --survey (default: schema.yaml beside it)")
    b.add_argument("--json", help="also write the results to this JSON file")
    b.set_defaults(run=bench)
    rp = sub.add_parser(
        "refine-plan",
        help="runs of each Table 2 row's refined distances against the fixed grid, on the paper's distances",
    )
    rp.add_argument("--config", default="config/table2.yaml", help="the refined survey (default config/table2.yaml)")
    rp.add_argument("--fixed", default="config/paper.yaml", help="the fixed-grid survey (default config/paper.yaml)")
    rp.add_argument("--schema", help="the configurations' schema (default: schema.yaml beside --config)")
    rp.add_argument(
        "--reference", default="reports/reference/table2.csv", help="the paper's Table 2 (default %(default)s)"
    )
    rp.add_argument("--measured", help="an onset table (reports/table2/standard.csv) for core-hour estimates")
    rp.add_argument(
        "--full-run", help="with --measured: a full-length accreting run file, the fixed grid's cost of one"
    )
    rp.set_defaults(run=refine_plan)
    on = sub.add_parser("onsets", help="accretion distances and fractions of a per-run onset table (reports/table2/)")
    on.add_argument("file", help="an onset table, e.g. reports/table2/standard.csv")
    on.add_argument("--confidence", type=float, default=0.68, help="of the intervals (default 0.68)")
    on.add_argument("--samples", type=int, default=2000, help="bootstrap resamples (default 2000)")
    on.add_argument("--seed", type=int, default=1, help="of the bootstrap (default 1)")
    on.set_defaults(run=onsets_command)
    su = sub.add_parser("summary", help="run files' accretion outcome and steady state, one CSV row each")
    su.add_argument("run_files", nargs="+", help="netCDF files of `ringsim run`")
    su.add_argument("-o", "--output", help="the CSV to write (default: standard output)")
    su.add_argument("--q-h", type=float, default=5.0, help="Renyi exponent of the scaled H_q (default %(default)g)")
    su.add_argument(
        "--by-size", action="store_true", help="a size distribution's rows per size bin and pair of bins (Table 4)"
    )
    su.set_defaults(run=summary_command)
    an = sub.add_parser("animate", help="a run file's snapshots as a movie: GIF, or MP4 where ffmpeg is installed")
    an.add_argument("run_file", help="a netCDF file of `ringsim run`")
    an.add_argument("-o", "--output", required=True, help="the movie: NAME.gif or NAME.mp4")
    an.add_argument("--fps", type=float, default=4.0, help="frames (snapshots) per second (default %(default)g)")
    an.add_argument("--size", type=int, default=480, help="the movie's side in pixels (default %(default)d)")
    an.add_argument("--force", action="store_true", help="overwrite an existing movie")
    an.set_defaults(run=animate_command)
    v = sub.add_parser(
        "validate-fast",
        help="fast against paper mode over seeds: observables (Welch's t-test) and accretion counts",
        add_help=False,
    )
    v.set_defaults(run=None)
    known, rest = parser.parse_known_args(argv)
    if known.command == "validate-fast":
        from ringsim.studies.fast_validation import main as validate

        return validate(rest)
    args = parser.parse_args(argv)
    try:
        return int(args.run(args))
    except ValueError as err:
        print(f"ringsim: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())

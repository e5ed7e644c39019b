"""From per-run files to the survey's results: one dataset per experiment (`gather`), and per experiment the
accretion probabilities, accretion distances with bootstrap intervals, timescales and steady-state properties
(`analyse`). The workflow's gather and analyse rules call these; so can a user on their own files.

Units follow the run files: times in orbital periods, speeds in m s⁻¹, distances from the planet in km.
"""

from __future__ import annotations

import json
import math
import warnings
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from ringsim.diagnostics import measures as diagnostics
from ringsim.diagnostics.measures import Box
from ringsim.run.files import check_version, open_run

FloatArray = npt.NDArray[np.float64]
_TOL = 1e-6  # orbits: sample times are multiples of the cadence up to rounding

# Per-run scalars kept on (value, a_km, seed): name -> (units, long_name)
RUN_SCALARS: dict[str, tuple[str, str]] = {
    "accreted_2": ("1", "a clump survived >= 2 orbits after the discarded start (method 1)"),
    "accreted_8": ("1", "a clump survived >= 8 orbits after the discarded start (method 1)"),
    "aggregate_time_fraction": ("1", "fraction of the post-discard time with an aggregate (method 2)"),
    "mean_H_q": ("1", "mean H_q after the discarded start, q_H = 5, ~5 particles per cell (method 3)"),
    "mean_H_q_scaled": ("1", "mean H_q after the discarded start at the value's q_H (method 3, scaled)"),
    "T_acc": ("1", "orbital periods until the first aggregate (inf: none)"),
    "N_acc": ("1", f"{diagnostics.IMPACT} per particle before the first aggregate (both of a pair count; inf: none)"),
    "c_total": ("m s-1", "mean 3-D velocity dispersion after the discarded start"),
    "c_r": ("m s-1", "mean radial velocity dispersion after the discarded start"),
    "c_local": ("m s-1", "mean local velocity dispersion (10 nearest neighbours) after the discarded start"),
    "toomre_q": ("1", "mean Toomre Q (eq. 23) after the discarded start"),
    "impact_rate": (
        "1",
        f"{diagnostics.IMPACT} per particle per orbital period after the discarded start (both of a pair count)",
    ),
    "contact_rate": ("1", "contact onsets per particle per orbital period after the discarded start (re-contacts too)"),
    "spin_z_over_omega": ("1", "largest clump's spin omega_z/Omega, mean over the last 10 orbits"),
    "spin_z_over_omega_std": ("1", "its standard deviation over the last 10 orbits"),
    "mean_particle_spin_z_over_omega": ("1", "mean particle spin_z/Omega in the snapshots of the last 10 orbits"),
    "b_over_a": ("1", "largest clump's axis ratio b/a, mean over the last 10 orbits"),
    "b_over_a_std": ("1", "its standard deviation over the last 10 orbits"),
    "c_over_a": ("1", "largest clump's axis ratio c/a, mean over the last 10 orbits"),
    "c_over_a_std": ("1", "its standard deviation over the last 10 orbits"),
    "final_mass_fraction": ("1", "mass fraction in the largest clump at the end"),
    "mean_clump_mass_fraction": ("1", "mean mass fraction in the largest clump after the discarded start (0: none)"),
    "r_p": ("1", "r_p parameter (eq. 4-6) for identical particles of the scene's mean mass"),
    "r_p_extreme": ("1", "r_p for the largest and smallest particle"),
    "v_esc": ("m s-1", "escape speed of a particle pair"),
    "L_over_lambda_cr": ("1", "box side over the critical Toomre wavelength (eq. 24)"),
    "L": ("m", "box side"),
    "orbits": ("1", "orbital periods simulated"),
    "discard": ("1", "orbital periods discarded by the accretion analysis"),
    "wall_seconds": ("s", "wall time of the run"),
    "stopped_early": ("1", "1 where the run ended at its confirmed accretion (settings stop_when_accreted)"),
}

SIZE_SCALARS: dict[str, tuple[str, str]] = {
    "n_by_size": ("1", "particles per size bin"),
    "radius_by_size": ("m", "mean radius per size bin"),
    "mass_by_size": ("kg", "mean particle mass per size bin"),
    "c_total_by_size": ("m s-1", "3-D velocity dispersion per size bin after the discarded start"),
    "c_local_by_size": ("m s-1", "local velocity dispersion of particles of each size bin (snapshots after the start)"),
}
PAIR_SCALARS: dict[str, tuple[str, str]] = {
    **diagnostics.IMPACT_SPEEDS_BY_SIZE,
    "impacts_per_orbit_by_size": (
        "1",
        f"{diagnostics.IMPACT} per particle of the first bin per orbit with particles of the second bin (both of a "
        "pair count)",
    ),
    "contacts_per_orbit_by_size": (
        "1",
        "contact onsets (re-contacts within an impact too) per particle of the first bin per orbit with the second's",
    ),
}


# What a run that stopped at its accretion does not measure (NaN): whole-run results, steady-state means and the
# aggregate's last 10 orbits. Its accreted_2, T_acc and N_acc are those of the whole run.
WHOLE_RUN_SCALARS = (
    "accreted_8",
    "aggregate_time_fraction",
    "mean_H_q",
    "mean_H_q_scaled",
    "mean_renyi",
    "c_total",
    "c_r",
    "c_local",
    "toomre_q",
    "impact_rate",
    "contact_rate",
    "spin_z_over_omega",
    "spin_z_over_omega_std",
    "mean_particle_spin_z_over_omega",
    "b_over_a",
    "b_over_a_std",
    "c_over_a",
    "c_over_a_std",
    "final_mass_fraction",
    "c_total_by_size",
    "c_local_by_size",
    "impact_speed_by_size",
    "impact_relative_speed_by_size",
    "impacts_per_orbit_by_size",
    "contacts_per_orbit_by_size",
)


# --------------------------------------------------------------------------------------------------------------------
# One run


def _post(times: FloatArray, start: float) -> npt.NDArray[np.bool_]:
    return times >= start - _TOL


def _nanmean(values: Any) -> float:
    arr = np.asarray(values, dtype=np.float64)
    arr = arr[np.isfinite(arr)]
    return float(arr.mean()) if arr.size else math.nan


def _nanstd(values: Any) -> float:
    arr = np.asarray(values, dtype=np.float64)
    arr = arr[np.isfinite(arr)]
    return float(arr.std()) if arr.size else math.nan


def run_summary(ds: Any, q_h: float) -> dict[str, Any]:
    """The per-run scalars of :data:`RUN_SCALARS` (and, for a size distribution, of :data:`SIZE_SCALARS` and
    :data:`PAIR_SCALARS`) from one run's dataset; `q_h` the Renyi exponent of the scaled method 3."""
    times = np.asarray(ds["time"].values, dtype=np.float64)
    discard = float(ds.attrs["discard_orbits"])
    orbits = float(times[-1])
    post = _post(times, discard)
    out: dict[str, Any] = {name: float(ds[name].values) for name in ("accreted_2", "accreted_8")}
    for name in ("aggregate_time_fraction", "mean_H_q", "T_acc", "N_acc"):
        out[name] = float(ds[name].values)
    n = int(ds.sizes["particle"])
    grid = diagnostics.default_renyi_grid(n)
    renyi = ds["renyi"]
    if grid in renyi["renyi_grid"].values and np.any(np.isclose(renyi["renyi_q"].values, q_h)):
        q_index = int(np.flatnonzero(np.isclose(renyi["renyi_q"].values, q_h))[0])
        series = renyi.sel(renyi_grid=grid).values[:, q_index]
        out["mean_H_q_scaled"] = _nanmean(series[post])
    else:
        out["mean_H_q_scaled"] = math.nan
    out["mean_renyi"] = np.nanmean(renyi.values[post], axis=0) if post.any() else np.full(renyi.shape[1:], math.nan)
    for name in ("c_total", "c_r", "c_local", "toomre_q", "impact_rate", "contact_rate"):
        out[name] = _nanmean(ds[name].values[post])
    last = _post(times, orbits - 10.0)
    for name, key in (
        ("spin_z_over_omega", "aggregate_spin_z_over_omega"),
        ("b_over_a", "aggregate_b_over_a"),
        ("c_over_a", "aggregate_c_over_a"),
    ):
        out[name] = _nanmean(ds[key].values[last])
        out[f"{name}_std"] = _nanstd(ds[key].values[last])
    out["final_mass_fraction"] = float(np.nan_to_num(ds["aggregate_mass_fraction"].values[-1]))
    clumped = np.nan_to_num(np.asarray(ds["aggregate_mass_fraction"].values, dtype=np.float64)[post])
    out["mean_clump_mass_fraction"] = float(clumped.mean()) if clumped.size else math.nan
    omega = float(ds["derived_Omega"].values)
    if "spin_z" in ds and "snapshot" in ds.sizes:
        snap_last = _post(np.asarray(ds["snapshot"].values, float), orbits - 10.0)
        out["mean_particle_spin_z_over_omega"] = _nanmean(ds["spin_z"].values[snap_last] / omega)
    else:
        out["mean_particle_spin_z_over_omega"] = math.nan
    for name in ("r_p", "r_p_extreme", "v_esc", "L_over_lambda_cr", "L"):
        out[name] = float(ds[f"derived_{name}"].values)
    out["orbits"] = orbits
    out["discard"] = discard
    out["wall_seconds"] = float(ds.attrs["wall_seconds"])
    if "size_bin" in ds.sizes:
        out.update(_by_size(ds, post, discard, orbits))
    out["stopped_early"] = float(ds.attrs.get("stopped_early", 0))
    if out["stopped_early"]:  # ended at its accretion: no steady state, no last 10 orbits of the whole run
        for name in (n for n in WHOLE_RUN_SCALARS if n in out):
            out[name] = np.full_like(np.asarray(out[name], dtype=np.float64), math.nan)
    return out


def _by_size(ds: Any, post: npt.NDArray[np.bool_], discard: float, orbits: float) -> dict[str, Any]:
    edges = np.asarray(ds["size_bin_edges"].values, dtype=np.float64)
    radii = np.asarray(ds["radius"].values, dtype=np.float64)
    masses = np.asarray(ds["mass"].values, dtype=np.float64)
    bins = np.clip(np.searchsorted(edges, radii, side="right") - 1, 0, len(edges) - 2)
    k = len(edges) - 1
    n = np.bincount(bins, minlength=k).astype(np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):
        out: dict[str, Any] = {
            "n_by_size": n,
            "radius_by_size": np.bincount(bins, radii, minlength=k) / n,
            "mass_by_size": np.bincount(bins, masses, minlength=k) / n,
            "c_total_by_size": np.nanmean(ds["c_total_by_size"].values[post], axis=0),
        }
    L, omega, period = (float(ds[f"derived_{name}"].values) for name in ("L", "Omega", "period"))
    shear = str(ds.attrs.get("scene_frame", "hill")) == "hill"
    local = []
    snap_times = np.asarray(ds["snapshot"].values, dtype=np.float64)
    for s in np.flatnonzero(_post(snap_times, discard)):
        box_s = Box.at(L, omega, snap_times[s] * period, shear)
        pos = np.stack([ds[c].values[s] for c in "xyz"], axis=1)
        vel = np.stack([ds[c].values[s] for c in ("vx", "vy", "vz")], axis=1)
        local.append(diagnostics.local_dispersion_by_particle(pos, vel, box_s))
    if local:
        per_particle = np.mean(local, axis=0)
        out["c_local_by_size"] = np.sqrt(np.bincount(bins, per_particle**2, minlength=k) / n)
    else:
        out["c_local_by_size"] = np.full(k, math.nan)
    if "impact_count_by_size" in ds:
        span = max(orbits - discard, _TOL)
        for name in diagnostics.IMPACT_SPEEDS_BY_SIZE:
            out[name] = np.asarray(ds[name].values, dtype=np.float64)
        # impacts of a particle of bin i with particles of bin j (count is symmetric, each i-j impact once): an
        # impact between bins i != j is one impact of one particle of bin i, one within bin i is one of two
        for name, key in (("impacts", "impact_count_by_size"), ("contacts", "contact_count_by_size")):
            count = np.asarray(ds[key].values, dtype=np.float64)
            out[f"{name}_per_orbit_by_size"] = (count + np.diag(np.diag(count))) / n[:, None] / span
    else:
        for name in diagnostics.IMPACT_SPEEDS_BY_SIZE:
            out[name] = np.full((k, k), math.nan)
        out["impacts_per_orbit_by_size"] = np.full((k, k), math.nan)
        out["contacts_per_orbit_by_size"] = np.full((k, k), math.nan)
    return out


# --------------------------------------------------------------------------------------------------------------------
# One experiment


def gather(files: Sequence[str], experiment: Mapping[str, Any], survey: Mapping[str, Any]) -> Any:
    """One dataset for an experiment from its run files; `experiment` gives its name, dim, values (label, set,
    q_H), the time-series variables to keep and the (label, a_km, seed) point of each file, in order."""
    import xarray as xr

    points = [tuple(p) for p in experiment["points"]]
    if len(points) != len(files):
        raise ValueError(f"{len(files)} run files for {len(points)} points of experiment {experiment['name']}")
    labels = [v["label"] for v in experiment["values"]]
    q_of = {v["label"]: float(v["q_H"]) for v in experiment["values"]}
    a_all = sorted({int(p[1]) for p in points})
    seeds = sorted({int(p[2]) for p in points})
    shape = (len(labels), len(a_all), len(seeds))
    scalars = {name: np.full(shape, math.nan) for name in RUN_SCALARS}
    source = np.full(shape, "", dtype=object)
    summaries: dict[tuple[int, int, int], dict[str, Any]] = {}
    series: dict[tuple[int, int, int], dict[str, npt.NDArray[Any]]] = {}
    times_all: set[float] = set()
    renyi_coords: tuple[Any, Any] | None = None
    size_edges = None
    provenance: dict[str, str] = {}
    for path, (label, a_km, seed) in zip(files, points, strict=True):
        index = (labels.index(label), a_all.index(int(a_km)), seeds.index(int(seed)))
        run = open_run(path)
        check_version(run, path)
        summary = run_summary(run, q_of[label])
        summaries[index] = summary
        for name in RUN_SCALARS:
            scalars[name][index] = summary[name]
        source[index] = str(path)
        times = np.round(np.asarray(run["time"].values, dtype=np.float64), 6)
        times_all.update(times.tolist())
        series[index] = {"time": times, **{v: run[v].values for v in experiment["timeseries"] if v in run}}
        renyi_coords = (run["renyi_grid"].values, run["renyi_q"].values)
        if "size_bin" in run.sizes:
            size_edges = run["size_bin_edges"].values
        provenance.setdefault("ringsim_version", str(run.attrs.get("ringsim_version")))
        provenance.setdefault("git_commit", str(run.attrs.get("git_commit")))
        provenance.setdefault("cpu", str(run.attrs.get("cpu")))
    time_axis = np.array(sorted(times_all))
    coords: dict[str, Any] = {
        "value": ("value", np.array(labels, dtype=object), {"long_name": f"value of {experiment.get('dim') or 'run'}"}),
        "a_km": ("a_km", np.array(a_all, dtype=np.int64), {"units": "km", "long_name": "distance from Saturn"}),
        "seed": ("seed", np.array(seeds, dtype=np.int64), {"units": "1", "long_name": "random seed"}),
        "time": ("time", time_axis, {"units": "1", "long_name": "time in orbital periods"}),
    }
    numbers = _numeric(labels)
    if numbers is not None:
        coords["value_number"] = ("value", numbers, {"units": "1", "long_name": f"{experiment.get('dim')} as a number"})
    for key in sorted({k for v in experiment["values"] for k in v["set"]}):
        column = [v["set"].get(key, "") for v in experiment["values"]]
        if all(isinstance(c, (int, float)) and not isinstance(c, bool) for c in column):
            coords[f"value_{key.replace('.', '_')}"] = ("value", np.asarray(column, dtype=np.float64), {"units": "1"})
        else:
            coords[f"value_{key.replace('.', '_')}"] = ("value", np.array([str(c) for c in column], dtype=object), {})
    coords["q_H"] = ("value", np.array([q_of[v] for v in labels]), {"units": "1", "long_name": "q_H of method 3"})
    dims = ("value", "a_km", "seed")
    data: dict[str, Any] = {
        name: (dims, scalars[name], {"units": u, "long_name": ln}) for name, (u, ln) in RUN_SCALARS.items()
    }
    data["source"] = (dims, source, {"long_name": "run file holding this point"})
    if renyi_coords is not None:
        coords["renyi_grid"] = ("renyi_grid", renyi_coords[0], {"units": "1", "long_name": "Renyi grid cells per side"})
        coords["renyi_q"] = ("renyi_q", renyi_coords[1], {"units": "1", "long_name": "Renyi exponent q_H"})
        renyi = np.full(shape + (len(renyi_coords[0]), len(renyi_coords[1])), math.nan)
        for index, summary in summaries.items():
            if summary["mean_renyi"].shape == renyi.shape[3:]:
                renyi[index] = summary["mean_renyi"]
        data["mean_renyi"] = (
            dims + ("renyi_grid", "renyi_q"),
            renyi,
            {"units": "1", "long_name": "mean H_q after the discarded start per grid and exponent"},
        )
    for name in experiment["timeseries"]:
        arr = np.full(shape + (len(time_axis),), math.nan)
        for index, rec in series.items():
            if name in rec:
                arr[index + (np.searchsorted(time_axis, rec["time"]),)] = rec[name]
        data[f"ts_{name}"] = (dims + ("time",), arr, {"units": _units(name), "long_name": f"time series of {name}"})
    if size_edges is not None:
        k = len(size_edges) - 1
        coords["size_bin"] = ("size_bin", np.sqrt(size_edges[:-1] * size_edges[1:]), {"units": "m"})
        coords["size_bin_other"] = ("size_bin_other", np.sqrt(size_edges[:-1] * size_edges[1:]), {"units": "m"})
        for name, (u, ln) in SIZE_SCALARS.items():
            arr = np.full(shape + (k,), math.nan)
            for index, summary in summaries.items():
                if name in summary:
                    arr[index] = summary[name]
            data[name] = (dims + ("size_bin",), arr, {"units": u, "long_name": ln})
        for name, (u, ln) in PAIR_SCALARS.items():
            arr = np.full(shape + (k, k), math.nan)
            for index, summary in summaries.items():
                if name in summary:
                    arr[index] = summary[name]
            data[name] = (dims + ("size_bin", "size_bin_other"), arr, {"units": u, "long_name": ln})
    distinct = sorted(set(files))
    wall = sum(float(summaries[i]["wall_seconds"]) for i in summaries) if summaries else 0.0
    attrs = {
        "Conventions": "CF-1.10",
        "title": f"ringsim {survey['label']}: experiment {experiment['name']}",
        "survey": survey["label"],
        "reduced": survey.get("reduced", ""),
        "experiment": experiment["name"],
        "dim": experiment.get("dim") or "",
        "description": experiment.get("description", ""),
        "experiment_json": json.dumps(experiment, sort_keys=True),
        "survey_json": json.dumps(survey, sort_keys=True),
        "n_runs": len(distinct),
        "cpu_hours": wall / 3600.0,
        **provenance,
    }
    return xr.Dataset(data_vars=data, coords=coords, attrs=attrs)


def _numeric(labels: Sequence[str]) -> FloatArray | None:
    try:
        return np.array([float(label) for label in labels])
    except ValueError:
        return None


def _units(name: str) -> str:
    from ringsim.run.runner import VARIABLES

    return VARIABLES.get(name, ("1", ""))[0]


# --------------------------------------------------------------------------------------------------------------------
# Accretion distances


def accretion_distances(
    a_km: Sequence[float] | npt.NDArray[np.float64], accreted: npt.ArrayLike
) -> tuple[float, float]:
    """ "Accretion begins": the smallest distance at which at least one seed accretes; "continuous accretion":
    the smallest distance from which every seed at it and at every larger distance accretes (the paper's Table 2).
    `accreted` (A, S) holds 1/0 per distance and seed, NaN where a seed was not run. NaN when there is none."""
    a = np.asarray(a_km, dtype=np.float64)
    acc = np.asarray(accreted, dtype=np.float64)
    have = np.asarray(np.isfinite(acc).any(axis=1), dtype=bool)
    any_acc = np.array([np.nanmax(row) > 0.5 if h else False for row, h in zip(acc, have, strict=True)])
    all_acc = np.array([np.nanmin(row) > 0.5 if h else False for row, h in zip(acc, have, strict=True)])
    begins = float(a[have & any_acc].min()) if np.any(have & any_acc) else math.nan
    continuous = math.nan
    for k in np.flatnonzero(have)[::-1]:  # from the outermost distance inwards
        if not all_acc[k]:
            break
        continuous = float(a[k])
    return begins, continuous


def bootstrap_distances(
    a_km: Sequence[float] | npt.NDArray[np.float64],
    accreted: npt.ArrayLike,
    samples: int,
    confidence: float,
    seed: int,
) -> dict[str, float]:
    """:func:`accretion_distances` with intervals from resampling the seeds at every distance with replacement.
    Returns begins/continuous with _lo/_hi (the central `confidence` interval; NaN for a bound that falls where
    the resampled survey has no such distance) and _undefined, the fraction of resamples without one."""
    acc = np.asarray(accreted, dtype=np.float64)
    rng = np.random.default_rng(seed)
    begins, continuous = accretion_distances(a_km, acc)
    draws = np.full((samples, 2), math.nan)
    for b in range(samples):
        resampled = np.full_like(acc, math.nan)
        for k, row in enumerate(acc):
            ok = row[np.isfinite(row)]
            if ok.size:
                resampled[k, : ok.size] = rng.choice(ok, size=ok.size, replace=True)
        draws[b] = accretion_distances(a_km, resampled)
    lo_q, hi_q = (1 - confidence) / 2, (1 + confidence) / 2
    out = {"begins": begins, "continuous": continuous}
    for j, name in enumerate(("begins", "continuous")):
        col = draws[:, j]
        undefined = float(np.mean(~np.isfinite(col)))
        # an undefined resample lies beyond the outermost distance: sort it last
        ranked = np.sort(np.where(np.isfinite(col), col, math.inf))
        lo, hi = ranked[int(math.floor(lo_q * (samples - 1)))], ranked[int(math.ceil(hi_q * (samples - 1)))]
        out[f"{name}_lo"] = float(lo) if math.isfinite(lo) else math.nan
        out[f"{name}_hi"] = float(hi) if math.isfinite(hi) else math.nan
        out[f"{name}_undefined"] = undefined
    return out


def wilson_interval(successes: float, n: float, confidence: float) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (the fraction of seeds that accrete)."""
    if n <= 0:
        return math.nan, math.nan
    from scipy.stats import norm

    z = float(norm.ppf((1 + confidence) / 2))
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def analyse(ds: Any, bootstrap: Mapping[str, Any]) -> Any:
    """Per (value, a_km): accretion probabilities by methods 1-3 with their uncertainties, ω_acc and
    ω_acc/ω_coll (eqs. 32-33), steady-state means; per value: the accretion distances with bootstrap
    intervals. Keeps the gathered dataset's attributes."""
    import xarray as xr

    conf = float(bootstrap["confidence"])
    labels = list(ds["value"].values)
    a = np.asarray(ds["a_km"].values, dtype=np.float64)
    nv, na = len(labels), len(a)
    out: dict[str, Any] = {}

    def put(name: str, arr: Any, units: str, long_name: str, dims: tuple[str, ...] = ("value", "a_km")) -> None:
        out[name] = (dims, arr, {"units": units, "long_name": long_name})

    ran = ~np.isnan(ds["T_acc"].values)  # measured by every run (inf: no aggregate), unlike accreted_2
    n_runs = ran.sum(axis=2).astype(np.float64)
    put("n_seeds", n_runs, "1", "seeds run at this point")
    for s in ("2", "8"):
        acc = ds[f"accreted_{s}"].values
        k = np.nansum(acc, axis=2)
        n_measured = np.isfinite(acc).sum(axis=2).astype(np.float64)  # accreted_8: not in runs stopped early
        with np.errstate(invalid="ignore", divide="ignore"):
            p = np.where(n_measured > 0, k / n_measured, math.nan)
        lo = np.full((nv, na), math.nan)
        hi = np.full((nv, na), math.nan)
        for i in range(nv):
            for j in range(na):
                lo[i, j], hi[i, j] = wilson_interval(k[i, j], n_measured[i, j], conf)
        survive = f"surviving >= {s} orbits"
        put(f"p_accreted_{s}", p, "1", f"fraction of seeds with a clump {survive} (method 1)")
        put(f"p_accreted_{s}_lo", lo, "1", f"Wilson {conf:.0%} lower bound of p_accreted_{s}")
        put(f"p_accreted_{s}_hi", hi, "1", f"Wilson {conf:.0%} upper bound of p_accreted_{s}")

    def mean_sem(name: str) -> tuple[FloatArray, FloatArray]:
        v = np.asarray(ds[name].values, dtype=np.float64)
        finite = np.isfinite(v)
        count = finite.sum(axis=2)
        with np.errstate(invalid="ignore", divide="ignore"):
            mean = np.where(count > 0, np.nansum(np.where(finite, v, 0), axis=2) / count, math.nan)
            var = np.nansum(np.where(finite, (v - mean[..., None]) ** 2, 0), axis=2) / np.maximum(count - 1, 1)
            sem = np.where(count > 1, np.sqrt(var / count), math.nan)
        return mean, sem

    for name, units, what in (
        ("aggregate_time_fraction", "1", "fraction of the time with an aggregate (method 2)"),
        ("mean_H_q", "1", "H_q, q_H = 5 (method 3)"),
        ("mean_H_q_scaled", "1", "H_q at the value's q_H (method 3)"),
        ("c_total", "m s-1", "3-D velocity dispersion"),
        ("c_local", "m s-1", "local velocity dispersion"),
        ("toomre_q", "1", "Toomre Q"),
        ("impact_rate", "1", "impacts per particle per orbital period"),
        ("L_over_lambda_cr", "1", "L / lambda_cr"),
        ("r_p", "1", "r_p, identical particles"),
        ("r_p_extreme", "1", "r_p of the extreme mass ratio"),
        ("v_esc", "m s-1", "escape speed of a particle pair"),
        ("spin_z_over_omega", "1", "aggregate spin omega_z/Omega (last 10 orbits)"),
        ("b_over_a", "1", "aggregate b/a (last 10 orbits)"),
        ("c_over_a", "1", "aggregate c/a (last 10 orbits)"),
        ("mean_particle_spin_z_over_omega", "1", "mean particle spin_z/Omega (last 10 orbits)"),
    ):
        mean, sem = mean_sem(name)
        put(name, mean, units, f"seed mean of {what}")
        put(f"{name}_sem", sem, units, f"standard error over seeds of {what}")
    c_local_ratio = ds["c_local"] / ds["v_esc"]
    with np.errstate(invalid="ignore"):
        put("c_local_over_v_esc", c_local_ratio.mean("seed", skipna=True).values, "1", "seed mean of c_local/v_esc")
    # eqs. (32)-(33): 1/T_acc and 1/N_acc are 0 for a run without an aggregate
    for name, src, long_name in (
        ("omega_acc", "T_acc", "accretion frequency <1/T_acc> (eq. 32), per orbital period"),
        ("omega_acc_over_coll", "N_acc", "accretion frequency over impact frequency <1/N_acc> (eq. 33)"),
    ):
        with np.errstate(divide="ignore"):
            inv = 1.0 / np.asarray(ds[src].values, dtype=np.float64)  # inf -> 0; a point not run stays NaN
        with np.errstate(invalid="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # a point with no run at all: NaN
            put(name, np.nanmean(inv, axis=2), "1", long_name)
    wall = np.nansum(ds["wall_seconds"].values, axis=2)
    put("cpu_hours", wall / 3600.0, "h", "CPU-hours of the runs at this point")

    distances: dict[str, FloatArray] = {}
    for i in range(nv):
        result = bootstrap_distances(
            a, ds["accreted_2"].values[i], int(bootstrap["samples"]), conf, int(bootstrap["seed"]) + i
        )
        for key, value in result.items():
            distances.setdefault(key, np.full(nv, math.nan))[i] = value
    for key, arr in distances.items():
        what = "begins" if key.startswith("begins") else "continuous accretion"
        units = "1" if key.endswith("undefined") else "km"
        suffix = {"_lo": f" {conf:.0%} bootstrap lower bound", "_hi": f" {conf:.0%} bootstrap upper bound"}
        tail = next((v for k, v in suffix.items() if key.endswith(k)), "")
        if key.endswith("undefined"):
            tail = " fraction of bootstrap resamples without such a distance"
        put(
            f"{key}_km" if units == "km" else key,
            arr,
            units,
            f"accretion {what} (method 1, 2-orbit survival){tail}",
            dims=("value",),
        )
    coords = {name: ds[name] for name in ds.coords if set(ds[name].dims) <= {"value", "a_km"}}
    analysis = xr.Dataset(data_vars=out, coords=coords, attrs=dict(ds.attrs))
    analysis.attrs["bootstrap_json"] = json.dumps(dict(bootstrap), sort_keys=True)
    return analysis


# --------------------------------------------------------------------------------------------------------------------
# Accretion outcome against a knob's most accurate value


def accretion_deviation(ds: Any, reference: str, steady_a_km: float | None = None) -> list[dict[str, Any]]:
    """How each value of an analysed experiment (:func:`analyse`'s output) moves the accretion outcome away from the
    value `reference` (the knob's most accurate one), at the distances where both ran. Per value: the mean over
    those distances of |p(value) − p(reference)|, p the fraction of seeds accreting (method 1, 2-orbit survival;
    0 to 1), the smallest Fisher exact p-value of the two seed counts over the distances (a real difference is
    one below the chosen level), the shift of "accretion begins" (km, NaN where either has none), and the mean CPU
    seconds per run with its ratio to the reference's. With `steady_a_km` (a distance of the steady state, km), also
    the steady state's c_total there against the reference's: the relative difference, its standard error from the
    two seed means' standard errors, and Welch's two-sided p-value (Welch–Satterthwaite degrees of freedom); NaN
    where either did not run there or has fewer than 2 seeds."""
    from scipy import stats

    labels = [str(v) for v in ds["value"].values]
    if reference not in labels:
        raise ValueError(f"reference value {reference!r} is not allowed: the experiment has {', '.join(labels)}")
    p = np.asarray(ds["p_accreted_2"].values, dtype=np.float64)
    n = np.nan_to_num(np.asarray(ds["n_seeds"].values, dtype=np.float64))
    cpu_s = np.nan_to_num(np.asarray(ds["cpu_hours"].values, dtype=np.float64)) * 3600.0
    begins = np.asarray(ds["begins_km"].values, dtype=np.float64)
    r = labels.index(reference)

    def seconds_per_run(i: int) -> float:
        return float(cpu_s[i].sum() / n[i].sum()) if n[i].sum() > 0 else math.nan

    def fisher_p(i: int, k: int) -> float:
        hits, ref_hits = round(p[i, k] * n[i, k]), round(p[r, k] * n[r, k])
        return float(stats.fisher_exact([[hits, n[i, k] - hits], [ref_hits, n[r, k] - ref_hits]]).pvalue)

    distances = [float(a) for a in ds["a_km"].values]
    at = distances.index(float(steady_a_km)) if steady_a_km is not None and float(steady_a_km) in distances else -1
    c = np.asarray(ds["c_total"].values, dtype=np.float64)[:, at] if at >= 0 else None
    se = np.asarray(ds["c_total_sem"].values, dtype=np.float64)[:, at] if at >= 0 else None

    def steady(i: int) -> tuple[float, float, float]:
        if c is None or se is None or min(n[i, at], n[r, at]) < 2 or not np.isfinite([c[i], c[r], se[i], se[r]]).all():
            return math.nan, math.nan, math.nan
        if i == r:
            return 0.0, 0.0, 1.0
        relative_se = math.hypot(se[i], se[r]) / c[r]
        if relative_se == 0.0:
            return float(c[i] / c[r] - 1.0), 0.0, math.nan
        welch = stats.ttest_ind_from_stats(  # the seeds' standard deviations from the standard errors of their means
            c[i], se[i] * math.sqrt(n[i, at]), n[i, at], c[r], se[r] * math.sqrt(n[r, at]), n[r, at], equal_var=False
        )
        return float(c[i] / c[r] - 1.0), float(relative_se), float(welch.pvalue)

    rows = []
    for i, label in enumerate(labels):
        both = (n[i] > 0) & (n[r] > 0)
        c_dev, c_dev_se, c_p = steady(i)
        p_values = [fisher_p(i, int(k)) for k in np.flatnonzero(both)]
        cost = seconds_per_run(i)
        rows.append(
            {
                "value": label,
                "reference": i == r,
                "distances": int(both.sum()),
                "runs": int(n[i].sum()),
                "outcome_deviation": float(np.mean(np.abs(p[i, both] - p[r, both]))) if both.any() else math.nan,
                "min_fisher_p": min(p_values) if p_values else math.nan,
                "begins_km": float(begins[i]),
                "begins_shift_km": float(begins[i] - begins[r]),
                "cpu_seconds_per_run": cost,
                "cost_ratio": cost / seconds_per_run(r),
                "c_total_deviation": c_dev,
                "c_total_deviation_se": c_dev_se,
                "c_total_p": c_p,
            }
        )
    return rows

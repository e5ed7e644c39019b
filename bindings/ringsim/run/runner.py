"""One scene to one netCDF file: diagnostics about 10 times per orbit, snapshots every 2 orbits, the
accretion results of the run, checkpoints to resume from, and an output that appears only complete.

The file (CF-style, compressed netCDF4) holds time series on ``time`` (orbital periods), snapshots on
``snapshot`` × ``particle``, the per-run results as scalars, and every scene parameter, derived quantity,
software version, git commit, CPU model, wall time and work counter as global attributes.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import sys
import time
import zipfile
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

import numpy as np
import numpy.typing as npt

from ringsim import _core
from ringsim.diagnostics import measures as diagnostics
from ringsim.diagnostics.measures import Box
from ringsim.provenance import cpu_model, software
from ringsim.run.files import check_output
from ringsim.scene import Scene
from ringsim.simulation import ContactOnsets, Simulation

CHECKPOINT_SUFFIX = ".checkpoint.npz"
RENYI_Q_DEFAULT = 5.0  # q_H of the paper's standard analysis
SURVIVAL_ORBITS = 2.0  # method 1's survival, the one that decides accretion (accreted_2)
LONG_SURVIVAL_ORBITS = 8.0  # accreted_8's


@dataclass(frozen=True)
class RunSettings:
    """How a run is sampled and kept; times in orbital periods."""

    orbits: float = 50.0
    sample_every: float = 0.1  # time-series cadence (the paper: about 10 per orbit)
    snapshot_every: float = 2.0  # full particle snapshots (the paper: every 2 orbits)
    checkpoint_every: float = 5.0  # 0: no checkpoints
    discard: float | None = None  # start discarded by the accretion analysis; None: 10 (16 for tau <= 0.1)
    n_min: int = 20  # members for a clump
    link_fraction: float = 0.05  # clump link: gap < link_fraction (r_i + r_j)
    # A run stops when ξ/(r_i + r_j) exceeds this: beyond it the centres are so close that the linear spring no
    # longer models an impact. The paper's size distribution at ω0/Ω = 400 reaches 0.13 for its fastest impacts
    # between small particles, so the bound leaves room for that.
    max_overlap: float = 0.25
    audit: bool = False  # fast mode's audit for missed contacts (Simulation.audit); about doubles its time
    # End the run once method 1's accretion is confirmed (a clump seen after the discarded start keeps its members
    # 2 orbits), checked every orbit: accreted_2, T_acc and N_acc are those of the whole run, while accreted_8,
    # methods 2-3 and the steady-state means, which need the whole run, are not measured (NaN).
    stop_when_accreted: bool = False
    renyi_grids: tuple[int, ...] = (4, 6, 8, 10, 16, 32)  # m_x = m_y stored for every sample (Fig. 4)
    renyi_q: tuple[float, ...] = (2.0, 3.0, 5.0, 10.0)

    def validate(self) -> None:
        """Raises ValueError naming a bad setting before any work."""

        def need(name: str, ok: bool, allowed: str) -> None:
            if not ok:
                raise ValueError(f"run setting '{name}' = {getattr(self, name)!r} is not allowed: {allowed}")

        finite = math.isfinite
        need("orbits", finite(self.orbits) and self.orbits > 0, "must be a finite number > 0")
        need(
            "sample_every", finite(self.sample_every) and 0 < self.sample_every <= self.orbits, "must be in (0, orbits]"
        )
        need(
            "snapshot_every",
            finite(self.snapshot_every) and self.snapshot_every >= self.sample_every,
            "must be a finite number >= sample_every",
        )
        need(
            "checkpoint_every",
            finite(self.checkpoint_every)
            and (self.checkpoint_every == 0 or self.checkpoint_every >= self.sample_every),
            "must be 0 (none) or a finite number >= sample_every",
        )
        need("discard", self.discard is None or (finite(self.discard) and self.discard >= 0), "must be None or >= 0")
        need("n_min", isinstance(self.n_min, int) and self.n_min >= 2, "must be an integer >= 2")
        need("link_fraction", finite(self.link_fraction) and 0 <= self.link_fraction < 1, "must be in [0, 1)")
        need("max_overlap", finite(self.max_overlap) and 0 < self.max_overlap < 1, "must be in (0, 1)")
        need("audit", isinstance(self.audit, bool), "must be true or false")
        need("stop_when_accreted", isinstance(self.stop_when_accreted, bool), "must be true or false")
        need("renyi_grids", all(isinstance(g, int) and g >= 1 for g in self.renyi_grids), "must be integers >= 1")
        need("renyi_q", all(finite(q) and q > 1 for q in self.renyi_q), "must be numbers > 1")

    def discard_for(self, scene: Scene) -> float:
        return self.discard if self.discard is not None else (16.0 if scene.tau <= 0.1 else 10.0)

    def require_accretion_window(self, scene: Scene) -> None:
        """Raises ValueError unless a run of `scene` can decide its accretion (method 1: a clump seen after the
        discarded start keeps its members SURVIVAL_ORBITS): what surveys and validate-fast compare."""
        discard = self.discard_for(scene)
        if self.orbits < discard + SURVIVAL_ORBITS - 1e-9:
            given = "" if self.discard is not None else f" (the default for tau = {scene.tau:g})"
            raise ValueError(
                f"run setting 'orbits' = {self.orbits:g} is not allowed with discard = {discard:g}{given}: accretion "
                f"needs orbits >= discard + {SURVIVAL_ORBITS:g} (a clump seen after the discarded start must keep its "
                "members that long); run longer or discard less"
            )


class RunError(RuntimeError):
    """A run that could not finish (unstable state, overlap beyond the bound); no output was written."""


# --------------------------------------------------------------------------------------------------------------------
# Sampling


@dataclass
class Sampler:
    """Collects the time series and snapshots of one run; everything in it is a function of the states it saw,
    so a resumed run rebuilds the same records."""

    scene: Scene
    settings: RunSettings
    n: int
    size_edges: npt.NDArray[np.float64] | None
    records: dict[str, list[Any]] = dataclasses.field(default_factory=dict)
    snapshots: dict[str, list[Any]] = dataclasses.field(default_factory=dict)
    # After the discarded start, by size bins (impact_speed_table), summed: "impact_count", "contact_count" (every
    # onset), "impact_sum_sq" and "impact_relative_sum_sq" (the impacts' squared normal and whole relative speeds)
    by_size: dict[str, npt.NDArray[np.float64]] = dataclasses.field(default_factory=dict)
    last_impacts: int = 0
    last_contacts: int = 0
    last_time: float = 0.0

    def add(self, name: str, value: Any) -> None:
        self.records.setdefault(name, []).append(value)

    def sample(self, sim: Simulation, discard: float) -> None:
        s = self.settings
        t = orbits_of(sim)
        box = Box.of(sim)
        pos, vel, radii, masses = sim.positions, sim.velocities, sim.radii, sim.masses
        d = sim.derived
        self.add("time", t)
        self.add("energy", sim.energy())
        disp = diagnostics.velocity_dispersions(pos, vel, box.omega, box.shear)
        for key in ("c_total", "c_r", "c_theta", "c_z"):
            self.add(key, disp[key])
        self.add("c_local", diagnostics.local_dispersion(pos, vel, box))
        self.add("toomre_q", diagnostics.toomre_q(disp["c_r"], box.omega, d["Sigma"]))
        counters = sim.counters
        impacts, contacts = int(counters["impacts"]), int(counters["contacts"])
        span = t - self.last_time
        for name, count, before in (
            ("impact_rate", impacts, self.last_impacts),
            ("contact_rate", contacts, self.last_contacts),
        ):
            since = diagnostics.impacts_per_particle(count - before, self.n)
            self.add(name, since / span if span > 0 else math.nan)
        self.add("impacts_per_particle", diagnostics.impacts_per_particle(impacts, self.n))
        onsets = sim.drain_impacts()
        speed = onsets.speed[onsets.impact]
        self.add("impact_speed_rms", float(np.sqrt(np.mean(speed**2))) if len(speed) else math.nan)
        if self.size_edges is not None and t > discard:
            self.add_by_size(onsets, radii)
        self.last_impacts, self.last_contacts, self.last_time = impacts, contacts, t
        table = diagnostics.renyi_table(pos[:, 0], pos[:, 1], box.L, s.renyi_grids, s.renyi_q)
        self.add("renyi", table)
        grid = diagnostics.default_renyi_grid(self.n)
        self.add("H_q", diagnostics.renyi_entropy(pos[:, 0], pos[:, 1], box.L, grid, grid, RENYI_Q_DEFAULT))
        clumps = diagnostics.find_clumps(pos, vel, radii, box, s.link_fraction, s.n_min)
        self.add("clump_label", clumps.labels.astype(np.int32))
        self.add("n_clumps", len(clumps.sizes))
        self.add("max_overlap", clumps.max_overlap)
        aggregate = _nan_aggregate()
        if len(clumps.sizes):
            members = clumps.labels == 0
            aggregate = diagnostics.aggregate_properties(
                clumps.unwrapped[members],
                clumps.unwrapped_velocities[members],
                sim.spins[members],
                masses[members],
                radii[members],
                box.omega,
                self.scene.friction.law == "coulomb",
            )
            aggregate["mass_fraction"] = aggregate["mass"] / float(masses.sum())
        for key in AGGREGATE_KEYS:
            self.add(f"aggregate_{key}", aggregate[key])
        if self.size_edges is not None:
            by_size = diagnostics.dispersions_by_size(pos, vel, radii, box.omega, self.size_edges, box.shear)
            for key in ("c_total", "c_r", "c_theta", "c_z"):
                self.add(f"{key}_by_size", by_size[key])

    def add_by_size(self, onsets: ContactOnsets, radii: npt.NDArray[np.float64]) -> None:
        """The impacts' counts and squared speeds between size bins, and the counts of all contact onsets."""
        assert self.size_edges is not None
        hit = onsets.impact
        rms, count = diagnostics.impact_speed_table(
            onsets.i[hit], onsets.j[hit], onsets.speed[hit], radii, self.size_edges
        )
        relative, _ = diagnostics.impact_speed_table(
            onsets.i[hit], onsets.j[hit], onsets.relative_speed[hit], radii, self.size_edges
        )
        _, contacts = diagnostics.impact_speed_table(onsets.i, onsets.j, onsets.speed, radii, self.size_edges)
        added = {
            "impact_count": count,
            "contact_count": contacts,
            "impact_sum_sq": np.nan_to_num(rms**2 * count),
            "impact_relative_sum_sq": np.nan_to_num(relative**2 * count),
        }
        for key, value in added.items():
            self.by_size[key] = self.by_size.get(key, 0.0) + value

    def snapshot(self, sim: Simulation) -> None:
        self.snapshots.setdefault("snapshot_time", []).append(orbits_of(sim))
        self.snapshots.setdefault("positions", []).append(sim.positions.copy())
        self.snapshots.setdefault("velocities", []).append(sim.velocities.copy())
        if self.scene.friction.law == "coulomb":
            self.snapshots.setdefault("spins", []).append(sim.spins.copy())

    # Checkpoints store the records as arrays under prefixed names.
    def to_arrays(self) -> dict[str, npt.NDArray[Any]]:
        out = {f"rec/{k}": np.asarray(v) for k, v in self.records.items()}
        out.update({f"snap/{k}": np.asarray(v) for k, v in self.snapshots.items()})
        out.update({f"size/{k}": v for k, v in self.by_size.items()})
        out["last"] = np.array([self.last_impacts, self.last_time, self.last_contacts])
        return out

    def load_arrays(self, arrays: dict[str, npt.NDArray[Any]]) -> None:
        for key, value in arrays.items():
            if key.startswith("rec/"):
                self.records[key[4:]] = list(value)
            elif key.startswith("snap/"):
                self.snapshots[key[5:]] = list(value)
            elif key.startswith("size/"):
                self.by_size[key[5:]] = value
        last = arrays["last"]
        self.last_impacts, self.last_time, self.last_contacts = int(last[0]), float(last[1]), int(last[2])


def orbits_of(sim: Simulation) -> float:
    """Simulated time in orbits, rounded to 1e-9 so that sample times read as the multiples they are (0.5, not
    0.49999999999999994); the state itself is at the exact step."""
    return round(sim.orbits, 9)


AGGREGATE_KEYS = ("n_members", "mass_fraction", "spin_z_over_omega", "a", "b_over_a", "c_over_a", "long_axis_angle_deg")


def _nan_aggregate() -> dict[str, float]:
    return {key: (0.0 if key == "n_members" else math.nan) for key in AGGREGATE_KEYS} | {"mass": 0.0}


# --------------------------------------------------------------------------------------------------------------------
# The file


VARIABLES: dict[str, tuple[str, str]] = {  # name: (units, long_name)
    "energy": ("J", "energy integral (A.1)"),
    "c_total": ("m s-1", "3-D velocity dispersion relative to the shear flow"),
    "c_r": ("m s-1", "radial velocity dispersion"),
    "c_theta": ("m s-1", "tangential velocity dispersion relative to the shear flow"),
    "c_z": ("m s-1", "vertical velocity dispersion"),
    "c_local": ("m s-1", "velocity dispersion among each particle's 10 nearest neighbours"),
    "toomre_q": ("1", "Toomre parameter Q from c_r (eq. 23)"),
    "impact_rate": (
        "1",
        f"{diagnostics.IMPACT} per particle per orbital period since the previous sample (both of a pair count)",
    ),
    "contact_rate": ("1", "contact onsets (re-contacts within an impact included) per particle per orbital period"),
    "impacts_per_particle": ("1", f"{diagnostics.IMPACT} per particle since the start (both of a pair count)"),
    "impact_speed_rms": ("m s-1", "rms normal approach speed of the impacts since the previous sample"),
    "renyi": ("1", "Renyi entropy H_q (eq. 25) for grids m_x = m_y and exponents q_H"),
    "H_q": ("1", "Renyi entropy H_q (eq. 25), about 5 particles per cell, q_H = 5"),
    "clump_label": ("1", "clump of each particle by decreasing size, -1 outside clumps"),
    "n_clumps": ("1", "number of clumps"),
    "max_overlap": ("1", "largest overlap xi/(r_i + r_j)"),
    "aggregate_n_members": ("1", "particles in the largest clump"),
    "aggregate_mass_fraction": ("1", "mass fraction in the largest clump"),
    "aggregate_spin_z_over_omega": ("1", "spin of the largest clump, omega_z/Omega (inertial)"),
    "aggregate_a": ("m", "long semi-axis of the largest clump as a homogeneous ellipsoid"),
    "aggregate_b_over_a": ("1", "axis ratio b/a of the largest clump"),
    "aggregate_c_over_a": ("1", "axis ratio c/a of the largest clump"),
    "aggregate_long_axis_angle_deg": ("degree", "angle of the largest clump's long axis to the radial direction"),
    "c_total_by_size": ("m s-1", "3-D velocity dispersion per size bin"),
    "c_r_by_size": ("m s-1", "radial velocity dispersion per size bin"),
    "c_theta_by_size": ("m s-1", "tangential velocity dispersion per size bin"),
    "c_z_by_size": ("m s-1", "vertical velocity dispersion per size bin"),
}

RESULTS: dict[str, tuple[str, str]] = {
    "accreted_2": ("1", "a clump survived >= 2 orbits after the discarded start (method 1)"),
    "accreted_8": ("1", "a clump survived >= 8 orbits after the discarded start (method 1)"),
    "aggregate_time_fraction": ("1", "fraction of the post-discard time with an aggregate present (method 2)"),
    "mean_H_q": ("1", "mean H_q after the discarded start (method 3)"),
    "T_acc": ("1", "orbital periods until the first aggregate (inf: none)"),
    "N_acc": ("1", f"{diagnostics.IMPACT} per particle before the first aggregate (both of a pair count; inf: none)"),
}

DERIVED_UNITS = {
    "Omega": "s-1",
    "period": "s",
    "L": "m",
    "Sigma": "kg m-2",
    "r_p": "1",
    "r_p_extreme": "1",
    "lambda_cr": "m",
    "L_over_lambda_cr": "1",
    "v_esc": "m s-1",
    "D_clump": "m",
    "omega0": "s-1",
    "impact_duration": "s",
    "dt": "s",
    "steps_per_gravity": "1",
    "steps_per_orbit": "1",
    "c_init": "m s-1",
}


def _flat(prefix: str, data: dict[str, Any]) -> dict[str, Any]:
    """Nested scene data as netCDF-safe attributes: booleans as 0/1, None as 'none'."""
    out: dict[str, Any] = {}
    for key, value in data.items():
        if isinstance(value, dict):
            out.update(_flat(f"{prefix}{key}_", value))
        elif isinstance(value, bool):
            out[f"{prefix}{key}"] = int(value)
        elif value is None:
            out[f"{prefix}{key}"] = "none"
        else:
            out[f"{prefix}{key}"] = value
    return out


# Results that need the whole run: not measured (NaN) in a run that stopped at its accretion.
WHOLE_RUN_RESULTS = ("accreted_8", "aggregate_time_fraction", "mean_H_q")


def unmeasured_results(orbits: float, discard: float, stop: EarlyStop | None) -> dict[str, str]:
    """The results of RESULTS that a run of `orbits` with the start `discard` discarded cannot measure, and why: a
    survival not decidable before the run ends (a clump seen after the discarded start must be followed that long)
    and the whole-run results of a run that stopped at its accretion. T_acc and N_acc do not depend on the discard."""
    out: dict[str, str] = {}
    for name, survival in (("accreted_2", SURVIVAL_ORBITS), ("accreted_8", LONG_SURVIVAL_ORBITS)):
        if orbits < discard + survival - 1e-9:
            out[name] = (
                f"the run's {orbits:g} orbits end before a clump seen after the discarded {discard:g} could be "
                f"followed {survival:g} orbits"
            )
    if orbits <= discard + 1e-9:
        for name in ("aggregate_time_fraction", "mean_H_q"):
            out[name] = f"the run's {orbits:g} orbits end within the discarded start ({discard:g} orbits)"
    if stop is not None:
        out.update({name: "the run stopped at its accretion" for name in WHOLE_RUN_RESULTS if name not in out})
    return out


@dataclass(frozen=True)
class EarlyStop:
    """Why and when a run ended before settings.orbits."""

    orbits: float  # when it stopped
    aggregate_orbits: float  # the sample of the clump that confirmed the accretion

    @property
    def reason(self) -> str:
        return (
            f"accretion confirmed: the clump seen at t = {self.aggregate_orbits:g} orbits (after the discarded start) "
            f"kept its members {SURVIVAL_ORBITS:g} orbits (method 1)"
        )


class AccretionWatch:
    """Finds, as samples arrive, the first clump after the discarded start that keeps its members
    SURVIVAL_ORBITS (diagnostics.first_lasting_clump); a function of the records alone, so a resumed run stops
    where the uninterrupted one does."""

    def __init__(self, discard: float, n_min: int) -> None:
        self.discard, self.n_min, self.start = discard, n_min, 0

    def confirmed(self, records: dict[str, list[Any]]) -> float | None:
        """The time (orbits) of the confirming clump's sample, or None."""
        times = np.asarray(records["time"], dtype=np.float64)
        self.start = max(self.start, int(np.searchsorted(times, self.discard - 1e-9)))
        if self.start >= len(times):
            return None
        labels = np.asarray(records["clump_label"][self.start :])
        found, decided = diagnostics.first_lasting_clump(labels, times[self.start :], self.n_min, SURVIVAL_ORBITS)
        if found is not None:
            return float(times[self.start + found])
        self.start += decided
        return None


def build_dataset(
    sim: Simulation, sampler: Sampler, settings: RunSettings, wall_seconds: float, stop: EarlyStop | None = None
) -> Any:
    import xarray as xr

    rec = sampler.records
    times = np.asarray(rec["time"], dtype=float)
    coords: dict[str, Any] = {
        "time": ("time", times, {"units": "1", "long_name": "time in orbital periods"}),
        "particle": ("particle", np.arange(sampler.n, dtype=np.int32), {"units": "1", "long_name": "particle index"}),
        "renyi_grid": (
            "renyi_grid",
            np.asarray(settings.renyi_grids, np.int32),
            {"units": "1", "long_name": "Renyi grid cells per side"},
        ),
        "renyi_q": ("renyi_q", np.asarray(settings.renyi_q, float), {"units": "1", "long_name": "Renyi exponent q_H"}),
    }
    data: dict[str, Any] = {}
    for name, values in rec.items():
        if name == "time":
            continue
        units, long_name = VARIABLES[name]
        array = np.asarray(values)
        dims: tuple[str, ...] = ("time",)
        if name == "renyi":
            dims = ("time", "renyi_grid", "renyi_q")
        elif name == "clump_label":
            dims = ("time", "particle")
        elif name.endswith("_by_size"):
            dims = ("time", "size_bin")
        data[name] = (dims, array, {"units": units, "long_name": long_name})
    data["time_seconds"] = ("time", times * sim.derived["period"], {"units": "s", "long_name": "time"})

    snaps = sampler.snapshots
    if snaps:
        coords["snapshot"] = (
            "snapshot",
            np.asarray(snaps["snapshot_time"], float),
            {"units": "1", "long_name": "snapshot time in orbital periods"},
        )
        for key, units, label in (("positions", "m", ""), ("velocities", "m s-1", "v"), ("spins", "rad s-1", "spin_")):
            if key not in snaps:
                continue
            stack = np.asarray(snaps[key])
            for axis, name in enumerate("xyz"):
                var = f"{label}{name}" if key != "positions" else name
                what = {"positions": "position", "velocities": "velocity", "spins": "inertial spin"}[key]
                data[var] = (
                    ("snapshot", "particle"),
                    stack[:, :, axis],
                    {"units": units, "long_name": f"{what} {name} (rotating frame: x radial, y along the orbit)"},
                )
    data["radius"] = ("particle", np.asarray(sim.radii), {"units": "m", "long_name": "particle radius"})
    data["mass"] = ("particle", np.asarray(sim.masses), {"units": "kg", "long_name": "particle mass"})
    if sampler.size_edges is not None:
        edges = sampler.size_edges
        coords["size_bin"] = (
            "size_bin",
            np.sqrt(edges[:-1] * edges[1:]),
            {"units": "m", "long_name": "size bin centre (geometric)"},
        )
        data["size_bin_edges"] = ("size_bin_edge", edges, {"units": "m", "long_name": "size bin edges"})
        sums = sampler.by_size
        if sums:
            count = sums["impact_count"]
            pair = ("size_bin", "size_bin_other")
            for name, sum_sq in (
                ("impact_speed_by_size", sums["impact_sum_sq"]),
                ("impact_relative_speed_by_size", sums["impact_relative_sum_sq"]),
            ):
                with np.errstate(invalid="ignore", divide="ignore"):
                    data[name] = (
                        pair,
                        np.sqrt(sum_sq / count),
                        {"units": "m s-1", "long_name": diagnostics.IMPACT_SPEEDS_BY_SIZE[name][1]},
                    )
            data["impact_count_by_size"] = (
                pair,
                count,
                {"units": "1", "long_name": f"{diagnostics.IMPACT} between size bins after the discarded start"},
            )
            data["contact_count_by_size"] = (
                pair,
                sums["contact_count"],
                {
                    "units": "1",
                    "long_name": "contact onsets (re-contacts too) between size bins after the discarded start",
                },
            )

    discard = settings.discard_for(sampler.scene)
    summary = diagnostics.accretion_summary(
        times,
        np.asarray(rec["clump_label"]),
        np.asarray(rec["H_q"], float),
        np.asarray(rec["impacts_per_particle"], float),
        discard,
        n_min=settings.n_min,
    )
    unmeasured = unmeasured_results(float(times[-1]), discard, stop)
    for name, (units, long_name) in RESULTS.items():
        value = math.nan if name in unmeasured else float(summary[name])
        if name in unmeasured:
            long_name += f"; not measured: {unmeasured[name]}"
        data[name] = ((), value, {"units": units, "long_name": long_name})
    derived = sim.derived
    for name, units in DERIVED_UNITS.items():
        data[f"derived_{name}"] = ((), float(derived[name]), {"units": units, "long_name": f"derived {name}"})

    counters = sim.counters
    attrs: dict[str, Any] = {
        "Conventions": "CF-1.10",
        "title": f"ringsim run: a = {sampler.scene.a_km:g} km, N = {sampler.n}, seed {sampler.scene.seed}",
        "source": f"{software()}, {sampler.scene.stepping} mode",
        "history": f"{time.strftime('%Y-%m-%dT%H:%M:%SZ', time.gmtime())} ringsim run",
        "ringsim_version": _core.__version__,
        "git_commit": _core.__git_commit__,
        "cpu": cpu_model(),
        "wall_seconds": wall_seconds,
        "discard_orbits": discard,
        "scene_json": json.dumps(sampler.scene.as_dict()),
        "settings_json": json.dumps(dataclasses.asdict(settings)),
        "derived_units": json.dumps(DERIVED_UNITS),
    }
    attrs.update(_flat("scene_", sampler.scene.as_dict()))
    attrs.update({f"derived_{k}": float(v) for k, v in derived.items()})
    attrs.update(
        {f"settings_{k}": v for k, v in _flat("", dataclasses.asdict(settings)).items() if not isinstance(v, tuple)}
    )
    attrs["settings_renyi_grids"] = np.asarray(settings.renyi_grids, np.int32)
    attrs["settings_renyi_q"] = np.asarray(settings.renyi_q, float)
    attrs.update({f"counter_{k}": v for k, v in counters.items()})
    attrs["stopped_early"] = int(stop is not None)
    if stop is not None:
        attrs["stopped_at_orbits"] = stop.orbits
        attrs["stop_reason"] = stop.reason
    return xr.Dataset(data_vars=data, coords=coords, attrs=attrs)


def write_atomic(dataset: Any, output: Path) -> None:
    """Writes to a temporary name beside the output, then renames: the output appears only complete. Numeric
    arrays are compressed (netCDF4 cannot compress variable-length strings)."""
    tmp = output.with_name(f".{output.name}.tmp-{os.getpid()}")
    encoding = {
        name: {"zlib": True, "complevel": 4}
        for name, var in dataset.data_vars.items()
        if var.ndim > 0 and np.issubdtype(var.dtype, np.number)
    }
    try:
        dataset.to_netcdf(tmp, engine="netcdf4", format="NETCDF4", encoding=encoding)
        os.replace(tmp, output)
    finally:
        tmp.unlink(missing_ok=True)


# --------------------------------------------------------------------------------------------------------------------
# Checkpoints


def checkpoint_path(output: Path) -> Path:
    return output.with_name(output.name + CHECKPOINT_SUFFIX)


def save_checkpoint(
    path: Path, sim: Simulation, sampler: Sampler, sample_index: int, identity: str, wall_seconds: float = 0.0
) -> None:
    """`wall_seconds`: the run's wall time so far, carried over so that a resumed run's file gives the whole."""
    state = sim.checkpoint()
    arrays: dict[str, Any] = {f"core/{k}": np.asarray(v) for k, v in state.items() if k != "counters"}
    arrays["core_counters"] = np.asarray(json.dumps(state["counters"]))
    arrays.update(sampler.to_arrays())
    arrays["sample_index"] = np.asarray(sample_index)
    arrays["identity"] = np.asarray(identity)
    arrays["wall_seconds"] = np.asarray(wall_seconds)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        with open(tmp, "wb") as f:
            np.savez(f, **arrays)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


class CheckpointError(ValueError):
    """A checkpoint that cannot be resumed: damaged, or of another scene or settings."""


def load_checkpoint(path: Path, identity: str) -> tuple[dict[str, Any], dict[str, Any], int]:
    try:
        with open(path, "rb") as stream, np.load(stream, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
        saved = str(arrays.pop("identity"))
        core_counters = json.loads(str(arrays.pop("core_counters")))
        sample_index = int(arrays.pop("sample_index"))
    except (OSError, EOFError, ValueError, KeyError, TypeError, zipfile.BadZipFile, zlib.error) as err:
        # numpy's own advice for some of these (allow_pickle=True) would execute the file's content: never
        detail = str(err).splitlines()[0] if str(err) else ""
        detail = detail if len(detail) <= 80 else detail[:77] + "..."  # zipfile quotes raw bytes at length
        reason = "not a checkpoint (no saved arrays)" if "pickle" in str(err) else f"{type(err).__name__}: {detail}"
        raise CheckpointError(
            f"checkpoint {path} is damaged ({reason}): remove it, or run with --force to start again from the beginning"
        ) from err
    if saved != identity:
        written_by = _version_of(saved)
        if written_by != _core.__version__:
            raise CheckpointError(
                f"checkpoint {path} was written by ringsim {written_by}, this is {_core.__version__}: a checkpoint "
                "continues only in the version that wrote it; remove it or run with --force"
            )
        raise CheckpointError(f"checkpoint {path} belongs to another scene or settings; remove it or run with --force")
    core = {k[5:]: v for k, v in arrays.items() if k.startswith("core/")}
    for key in ("step", "gravity_valid", "gravity_t0", "paper_until", "paper_span"):
        if key in core:  # paper_until, paper_span: absent from checkpoints of earlier versions
            core[key] = core[key].item()
    core["counters"] = core_counters
    rest = {k: v for k, v in arrays.items() if not k.startswith("core/")}
    rest.setdefault("wall_seconds", np.asarray(0.0))  # absent from checkpoints of earlier versions
    return core, rest, sample_index


def _version_of(identity: str) -> str:
    """The ringsim version in a checkpoint's identity (run_identity), "unknown" if it holds none."""
    try:
        return str(json.loads(identity).get("version", "unknown"))
    except (ValueError, AttributeError):
        return "unknown"


def remove_stale_temporaries(output: Path) -> None:
    """Removes what a killed run left half-written beside `output` (write_atomic's and save_checkpoint's temporary
    files, named with the writer's process id), unless that process still runs."""
    for stem in (output.name, checkpoint_path(output).name):
        for tmp in output.parent.glob(f".{stem}.tmp-*"):
            pid = tmp.name.rpartition("-")[2]
            if not (pid.isdigit() and _running(int(pid))):
                tmp.unlink(missing_ok=True)


def _running(pid: int) -> bool:
    if pid == os.getpid():
        return False  # this process writes nothing yet: a leftover of an earlier process with the same id
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def run_identity(scene: Scene, settings: RunSettings) -> str:
    """What a checkpoint must match to be resumed: the scene and the settings except the run length."""
    kept = dataclasses.asdict(settings) | {"orbits": None}
    return json.dumps({"scene": scene.as_dict(), "settings": kept, "version": _core.__version__}, sort_keys=True)


# --------------------------------------------------------------------------------------------------------------------
# Progress


class Progress:
    """A bar on a terminal, a log line every 5 % otherwise."""

    def __init__(self, total: float, stream: TextIO | None = None) -> None:
        self.total, self.stream = total, stream or sys.stderr
        self.tty = self.stream.isatty()
        self.start, self.last_logged = time.monotonic(), -1
        self.start_orbits: float | None = None

    def __call__(self, orbits: float) -> None:
        if self.start_orbits is None:
            self.start_orbits = orbits
        elapsed = time.monotonic() - self.start
        done = orbits - self.start_orbits
        rate = done / elapsed * 60 if elapsed > 0 and done > 0 else math.nan
        eta = (self.total - orbits) / rate * 60 if rate == rate and rate > 0 else math.nan
        fraction = orbits / self.total
        text = f"{orbits:7.2f}/{self.total:g} orbits, {rate:6.2f} orbits/min, ETA {_duration(eta)}"
        if self.tty:
            bar = "#" * int(30 * fraction)
            self.stream.write(f"\r[{bar:30s}] {text}")
            if fraction >= 1:
                self.stream.write("\n")
        elif int(fraction * 20) > self.last_logged:
            self.last_logged = int(fraction * 20)
            self.stream.write(f"ringsim run: {100 * fraction:5.1f} % {text}\n")
        self.stream.flush()


def _duration(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "--"
    minutes, sec = divmod(int(round(seconds)), 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours}h{minutes:02d}m{sec:02d}s" if hours else f"{minutes}m{sec:02d}s"


# --------------------------------------------------------------------------------------------------------------------
# The run


def run(
    scene: Scene,
    output: str | os.PathLike[str],
    settings: RunSettings = RunSettings(),
    *,
    force: bool = False,
    resume: bool = False,
    progress: Callable[[float], None] | None = None,
) -> Path:
    """Simulates `scene` for settings.orbits and writes one netCDF file at `output`; returns its path.

    Refuses, before any work, a bad scene or setting, an existing output (unless `force`) and `resume` without a
    checkpoint. Checkpoints go beside the output every settings.checkpoint_every orbits and are removed when the
    file is written; `resume` continues from the newest one and gives the same data as an uninterrupted run.
    Raises RunError (and writes no output) when the state becomes non-finite or an overlap exceeds the bound."""
    settings.validate()
    scene.validate()
    out = check_output(output)
    if out.exists() and not force:
        raise ValueError(f"output {out} exists: use --force to overwrite it")
    ckpt = checkpoint_path(out)
    identity = run_identity(scene, settings)
    if resume and not ckpt.exists():
        raise ValueError(f"no checkpoint to resume from: {ckpt} does not exist")
    if not resume and ckpt.exists():
        if not force:
            raise ValueError(
                f"checkpoint {ckpt} exists (an interrupted run of this output): continue it with --resume, or start "
                "again from the beginning with --force (which removes it)"
            )
        ckpt.unlink()
    remove_stale_temporaries(out)

    sim = Simulation(scene)
    sim.audit = settings.audit
    derived = sim.derived
    steps_per_orbit = derived["period"] / derived["dt"]
    steps_per_sample = max(1, round(settings.sample_every * steps_per_orbit))
    n_samples = max(1, round(settings.orbits * steps_per_orbit / steps_per_sample))
    per_snapshot = max(1, round(settings.snapshot_every / settings.sample_every))
    per_checkpoint = round(settings.checkpoint_every / settings.sample_every) if settings.checkpoint_every else 0
    edges = None
    if scene.sizes.law == "power_law":
        edges = diagnostics.size_bin_edges(scene.sizes.r_min, scene.sizes.r_max, 3)
    sampler = Sampler(scene, settings, scene.n_particles, edges)
    discard = settings.discard_for(scene)

    first = 0
    wall_before = 0.0  # a resumed run's time before its checkpoint
    if resume:
        core, arrays, first = load_checkpoint(ckpt, identity)
        wall_before = float(arrays.pop("wall_seconds"))
        try:
            sim.restore(core)
            sampler.load_arrays(arrays)
        except (KeyError, ValueError, TypeError, RuntimeError, IndexError) as err:
            raise CheckpointError(
                f"checkpoint {ckpt} is damaged (its saved state does not restore: {type(err).__name__}: {err}): "
                "remove it, or run with --force to start again from the beginning"
            ) from err
    else:
        sampler.sample(sim, discard)
        sampler.snapshot(sim)
    report = progress or (lambda orbits: None)
    report(sim.orbits)
    watch = AccretionWatch(discard, settings.n_min) if settings.stop_when_accreted else None
    per_watch = max(1, round(1.0 / settings.sample_every))  # the accretion is looked for every orbit
    stop = None
    started = time.monotonic()
    try:
        for k in range(first + 1, n_samples + 1):
            sim.advance(steps_per_sample)
            check_overlap(sim, settings.max_overlap)
            sampler.sample(sim, discard)
            if k % per_snapshot == 0:
                sampler.snapshot(sim)
            if watch is not None and k % per_watch == 0 and k < n_samples:
                seen = watch.confirmed(sampler.records)
                if seen is not None:
                    stop = EarlyStop(orbits_of(sim), seen)
                    break
            if per_checkpoint and k % per_checkpoint == 0 and k < n_samples:
                save_checkpoint(ckpt, sim, sampler, k, identity, wall_before + time.monotonic() - started)
            report(sim.orbits)
    except RuntimeError as err:  # the core's non-finite-state error
        raise RunError(str(err)) from err
    wall = wall_before + time.monotonic() - started
    dataset = build_dataset(sim, sampler, settings, wall_seconds=wall, stop=stop)
    write_atomic(dataset, out)
    ckpt.unlink(missing_ok=True)
    return out


def check_overlap(sim: Simulation, bound: float) -> None:
    c = sim.counters
    if c["max_overlap"] > bound:
        orbits = c["max_overlap_step"] * sim.derived["dt"] / sim.derived["period"]
        raise RunError(
            f"overlap xi/(r_i + r_j) = {c['max_overlap']:.3g} of particles {c['max_overlap_i']} and "
            f"{c['max_overlap_j']} at t = {orbits:.4f} orbits exceeds the bound {bound:g}: the impacts are too fast "
            "for this spring (raise impacts.omega0_over_omega)"
        )

"""ringsim.diagnostics.analysis: accretion distances and their bootstrap intervals on hand-made seed matrices, the
Wilson
interval, and the per-run summary and per-experiment dataset built from small run files."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from ringsim.diagnostics import analysis
from ringsim.diagnostics.analysis import accretion_distances, bootstrap_distances, wilson_interval
from ringsim.run.runner import RunSettings, run
from ringsim.scene import Scene

nan = math.nan
A = [120000, 130000, 140000, 150000, 160000]
# rows: distances A; columns: 3 seeds. Accretion begins at 130 000 km (one seed), continuous from 150 000 km.
MIXED = [
    [0, 0, 0],
    [0, 1, 0],
    [1, 1, 0],
    [1, 1, 1],
    [1, 1, 1],
]


def same(x: float, y: float) -> bool:
    return (math.isnan(x) and math.isnan(y)) or x == y


# --------------------------------------------------------------------------------------------------------------------
# Accretion distances


@pytest.mark.parametrize(
    ("accreted", "begins", "continuous"),
    [
        (MIXED, 130000, 150000),
        ([[0, 0, 0]] * 5, nan, nan),  # none accretes
        ([[1, 1, 1]] * 5, 120000, 120000),  # all accrete
        ([[0, 0, 0], [0, 0, 0], [0, 1, 0], [1, 0, 1], [0, 1, 1]], 140000, nan),  # never all seeds at the outermost
        ([[0, 0, 0], [1, 1, 1], [0, 0, 0], [1, 1, 1], [1, 1, 1]], 130000, 150000),  # a gap breaks continuity
        ([[0, 0, 0], [0, 0, 1], [1, 1, nan], [1, nan, nan], [1, 1, 1]], 130000, 140000),  # NaN: seeds not run
        ([[0, 0, 0], [1, 1, 1], [nan, nan, nan], [1, 1, 1], [1, 1, 1]], 130000, 130000),  # a distance not run
        ([[0, 0, 0], [0, 1, 1], [1, 1, 1], [1, 1, 1], [nan, nan, nan]], 130000, 140000),  # outermost not run
        ([[nan, nan, nan]] * 5, nan, nan),  # nothing run
    ],
    ids=["mixed", "none", "all", "no_continuous", "gap", "missing_seeds", "missing_row", "missing_outer", "empty"],
)
def test_accretion_distances(accreted: list[list[float]], begins: float, continuous: float) -> None:
    got = accretion_distances(A, np.array(accreted, dtype=float))
    assert same(got[0], begins) and same(got[1], continuous), got


def test_accretion_distances_takes_seed_columns_not_rows() -> None:
    # 2 distances x 4 seeds: only one seed accretes at the inner distance, all at the outer one
    assert accretion_distances([130000, 140000], [[0, 0, 1, 0], [1, 1, 1, 1]]) == (130000.0, 140000.0)


def test_bootstrap_mixed() -> None:
    """Resampling 3 seeds: row 130 000 loses its one accreting seed with p = (2/3)^3 = 0.30 (begins -> 140 000),
    row 140 000 gains all-accreting with p = 0.30 (continuous -> 140 000, or 130 000 with p = 0.01); so the 68 %
    interval of 'begins' is [130 000, 140 000] and that of 'continuous' [140 000, 150 000]."""
    out = bootstrap_distances(A, np.array(MIXED, float), samples=2000, confidence=0.68, seed=1)
    assert out["begins"] == 130000 and out["continuous"] == 150000
    assert (out["begins_lo"], out["begins_hi"]) == (130000, 140000)
    assert (out["continuous_lo"], out["continuous_hi"]) == (140000, 150000)
    assert out["begins_lo"] <= out["begins"] <= out["begins_hi"]
    assert out["continuous_lo"] <= out["continuous"] <= out["continuous_hi"]
    assert out["begins_undefined"] == 0.0 and out["continuous_undefined"] == 0.0
    again = bootstrap_distances(A, np.array(MIXED, float), samples=2000, confidence=0.68, seed=1)
    assert again == out  # the resampling seed fixes the result


def test_bootstrap_all_accreting_is_zero_width() -> None:
    out = bootstrap_distances(A, np.ones((5, 3)), samples=200, confidence=0.9, seed=3)
    for name in ("begins", "continuous"):
        assert out[name] == out[f"{name}_lo"] == out[f"{name}_hi"] == 120000
        assert out[f"{name}_undefined"] == 0.0


def test_bootstrap_none_accreting_is_undefined() -> None:
    out = bootstrap_distances(A, np.zeros((5, 3)), samples=100, confidence=0.68, seed=1)
    for name in ("begins", "continuous"):
        assert math.isnan(out[name]) and math.isnan(out[f"{name}_lo"]) and math.isnan(out[f"{name}_hi"])
        assert out[f"{name}_undefined"] == 1.0


def test_bootstrap_undefined_fraction_and_open_bounds() -> None:
    """Two seeds at the outer distance, one accreting: a resample loses it with p = 1/4 (no 'begins') and makes
    both accrete with p = 1/4 (a 'continuous'); a bound beyond the grid is NaN."""
    out = bootstrap_distances([130000, 140000], [[0, 0], [0, 1]], samples=4000, confidence=0.68, seed=2)
    assert out["begins"] == 140000 and math.isnan(out["continuous"])
    assert out["begins_undefined"] == pytest.approx(0.25, abs=0.03)
    assert out["continuous_undefined"] == pytest.approx(0.75, abs=0.03)
    assert out["begins_lo"] == 140000 and math.isnan(out["begins_hi"])
    assert out["continuous_lo"] == 140000 and math.isnan(out["continuous_hi"])


def test_bootstrap_resamples_only_the_seeds_that_ran() -> None:
    # the NaN seeds stay out: every resample of [1, 1, nan] is all-accreting
    out = bootstrap_distances([130000, 140000], [[0, 0, 0], [1, 1, nan]], samples=300, confidence=0.68, seed=1)
    assert out["continuous"] == out["continuous_lo"] == out["continuous_hi"] == 140000
    assert out["begins"] == out["begins_lo"] == out["begins_hi"] == 140000


# --------------------------------------------------------------------------------------------------------------------
# Wilson interval


def _wilson_by_hand(k: int, n: int, z: float) -> tuple[float, float]:
    p = k / n
    denominator = 1 + z * z / n
    centre = p + z * z / (2 * n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return (centre - half) / denominator, (centre + half) / denominator


@pytest.mark.parametrize(("k", "n"), [(3, 10), (0, 20), (20, 20), (1, 2), (7, 13)])
def test_wilson_interval(k: int, n: int) -> None:
    from scipy.stats import binomtest

    lo, hi = wilson_interval(k, n, 0.95)
    ref = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    assert lo == pytest.approx(ref.low, abs=1e-12) and hi == pytest.approx(ref.high, abs=1e-12)
    assert (lo, hi) == pytest.approx(_wilson_by_hand(k, n, 1.959963984540054), abs=1e-12)
    assert 0.0 <= lo <= k / n <= hi <= 1.0


def test_wilson_known_values() -> None:
    # 3 of 10 at 95 %: the textbook (0.1078, 0.6032); 68 % is narrower
    assert wilson_interval(3, 10, 0.95) == pytest.approx((0.10779, 0.60323), abs=5e-5)
    lo68, hi68 = wilson_interval(3, 10, 0.68)
    assert 0.10779 < lo68 < 0.3 < hi68 < 0.60323
    assert wilson_interval(0, 5, 0.68)[0] == 0.0 and wilson_interval(5, 5, 0.68)[1] == 1.0
    assert all(math.isnan(x) for x in wilson_interval(0, 0, 0.68))


# --------------------------------------------------------------------------------------------------------------------
# run_summary and gather on two small runs (config/smoke.yaml's scene, half an orbit)

SMOKE_SCENE = {"n_particles": 50, "gravity.r_grav": 10.0, "impacts.omega0_over_omega": 100}
SETTINGS = RunSettings(
    orbits=0.5, snapshot_every=0.2, checkpoint_every=0, discard=0.1, n_min=5, renyi_grids=(3, 4, 8), renyi_q=(2.0, 5.0)
)
# (label, omega0/Omega, a_km, seed) of the two runs
RUNS = [("100", 100, 140000, 1), ("200", 200, 170000, 2)]


@pytest.fixture(scope="module")
def run_files(tmp_path_factory: pytest.TempPathFactory) -> list[Path]:
    folder = tmp_path_factory.mktemp("analysis_runs")
    files = []
    for label, omega0, a_km, seed in RUNS:
        scene = Scene.standard().with_values(
            {**SMOKE_SCENE, "impacts.omega0_over_omega": omega0, "a_km": a_km, "seed": seed}
        )
        files.append(run(scene, folder / f"omega0_{label}.nc", SETTINGS))
    return files


@pytest.fixture(scope="module")
def gathered(run_files: list[Path]) -> xr.Dataset:
    experiment = {
        "name": "omega0",
        "dim": "omega0_over_omega",
        "description": "spring constant",
        "timeseries": ["H_q", "c_total"],
        "values": [
            {"label": label, "set": {"impacts.omega0_over_omega": omega0}, "q_H": 5.0, "a_km": [a_km]}
            for label, omega0, a_km, _ in RUNS
        ],
        "points": [[label, a_km, seed] for label, _, a_km, seed in RUNS],
    }
    survey = {"label": "test survey", "reduced": "half an orbit"}
    return analysis.gather([str(f) for f in run_files], experiment, survey)


def test_run_summary_matches_the_run_file(run_files: list[Path]) -> None:
    with xr.open_dataset(run_files[0]) as ds:
        ds = ds.load()
    summary = analysis.run_summary(ds, 5.0)
    assert set(analysis.RUN_SCALARS) <= set(summary)
    for name in ("accreted_2", "accreted_8", "aggregate_time_fraction", "mean_H_q", "T_acc", "N_acc"):
        assert same(summary[name], float(ds[name].values)), name
    for name in ("r_p", "r_p_extreme", "v_esc", "L_over_lambda_cr", "L"):
        assert summary[name] == float(ds[f"derived_{name}"].values), name
    assert summary["orbits"] == pytest.approx(0.5) and summary["discard"] == 0.1
    assert summary["wall_seconds"] == ds.attrs["wall_seconds"] > 0
    post = ds["time"].values >= 0.1 - 1e-6
    assert post.sum() == 5  # samples at 0.1 ... 0.5
    for name in ("c_total", "c_local", "toomre_q", "impact_rate"):
        assert summary[name] == pytest.approx(float(np.mean(ds[name].values[post]))), name
    scaled = ds["renyi"].sel(renyi_grid=3, renyi_q=5.0).values[post].mean()
    assert summary["mean_H_q_scaled"] == pytest.approx(float(scaled))
    assert summary["mean_renyi"].shape == (3, 2)
    assert summary["mean_renyi"][1, 0] == pytest.approx(float(ds["renyi"].sel(renyi_grid=4, renyi_q=2.0)[post].mean()))
    # a q_H the run did not keep gives NaN, not another exponent's value
    assert math.isnan(analysis.run_summary(ds, 9.0)["mean_H_q_scaled"])
    clumped = np.nan_to_num(ds["aggregate_mass_fraction"].values[post])
    assert summary["mean_clump_mass_fraction"] == pytest.approx(float(clumped.mean()))


def test_summary_command_tabulates_runs_by_what_tells_them_apart(run_files: list[Path], tmp_path: Path) -> None:
    """`ringsim summary`: one CSV row per run file with run_summary's scalars, the distance, the seed and the scene
    parameters that differ between the files (here ω0/Ω) and no others."""
    import csv

    from ringsim import cli

    out = tmp_path / "summary.csv"
    assert cli.main(["summary", *map(str, run_files), "-o", str(out)]) == 0
    with out.open(encoding="utf-8", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["file"] for r in rows] == [str(f) for f in run_files]
    header = list(rows[0])
    assert header[:4] == ["file", "a_km", "seed", "impacts.omega0_over_omega"]
    assert header[4:] == list(analysis.RUN_SCALARS)
    for row, (_, omega0, a_km, seed) in zip(rows, RUNS, strict=True):
        assert (float(row["a_km"]), int(row["seed"]), float(row["impacts.omega0_over_omega"])) == (a_km, seed, omega0)
    with xr.open_dataset(run_files[1]) as ds:
        expected = analysis.run_summary(ds.load(), 5.0)
    for name in ("c_total", "toomre_q", "impact_rate", "T_acc", "mean_clump_mass_fraction"):
        assert same(float(rows[1][name]), float(f"{expected[name]:.6g}")), name


def test_size_distribution_run_counts_impacts_and_contacts_by_size(
    tmp_path: Path, run_files: list[Path], capsys: pytest.CaptureFixture[str]
) -> None:
    """A power-law run's by-size tables: symmetric; impacts are at most the contact onsets in every pair of bins
    (and fewer in all: the layer's re-contacts of bound pairs); the impacts after the discarded start add up to
    what the impacts_per_particle series counts over the same span, since the discard falls on a sample. `ringsim
    summary --by-size` writes one row per bin and per pair of bins with run_summary's values."""
    import csv

    from ringsim import cli

    scene = Scene.standard().with_values(
        {
            **SMOKE_SCENE,
            "n_particles": 120,
            "a_km": 130000.0,
            "sizes.law": "power_law",
            "sizes.r_min": 0.5,
            "sizes.r_max": 2.0,
            "gravity.r_grav": 16.0,
            "seed": 3,
        }
    )
    path = run(scene, tmp_path / "sizes.nc", SETTINGS)
    with xr.open_dataset(path) as ds:
        ds = ds.load()
    impacts, contacts = ds["impact_count_by_size"].values, ds["contact_count_by_size"].values
    assert impacts.shape == (3, 3) and np.array_equal(impacts, impacts.T) and np.array_equal(contacts, contacts.T)
    assert np.all(impacts <= contacts) and np.triu(impacts).sum() < np.triu(contacts).sum()
    series = ds["impacts_per_particle"].values * 120 / 2.0  # pair impacts since the start
    at_discard = int(np.flatnonzero(np.isclose(ds["time"].values, 0.1))[0])
    assert np.triu(impacts).sum() == pytest.approx(series[-1] - series[at_discard], abs=1e-9)
    for name in ("impact_speed_by_size", "impact_relative_speed_by_size"):
        assert ds[name].attrs["units"] == "m s-1"
    speeds = ds["impact_relative_speed_by_size"].values
    assert np.all((speeds >= ds["impact_speed_by_size"].values)[impacts > 0])  # |v| >= its normal part
    out = tmp_path / "by_size.csv"
    assert cli.main(["summary", "--by-size", str(path), "-o", str(out)]) == 0
    with out.open(encoding="utf-8", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 3 + 9
    summary = analysis.run_summary(ds, 5.0)
    pair = next(r for r in rows if r["bin"] == "0" and r["other_bin"] == "2")
    assert float(pair["impacts_per_orbit_by_size"]) == pytest.approx(summary["impacts_per_orbit_by_size"][0, 2], 1e-5)
    assert float(pair["contacts_per_orbit_by_size"]) == pytest.approx(summary["contacts_per_orbit_by_size"][0, 2], 1e-5)
    small = next(r for r in rows if r["bin"] == "0" and r["other_bin"] == "")
    assert float(small["n_by_size"]) == summary["n_by_size"][0]
    assert cli.main(["summary", "--by-size", str(path), str(run_files[0]), "-o", str(tmp_path / "no.csv")]) != 0
    assert f"{run_files[0]} is not a run of a size distribution" in capsys.readouterr().err
    assert not (tmp_path / "no.csv").exists()


def test_gather_dims_coords_units(gathered: xr.Dataset) -> None:
    ds = gathered
    assert dict(ds.sizes)["value"] == 2 and dict(ds.sizes)["a_km"] == 2 and dict(ds.sizes)["seed"] == 2
    assert list(ds["value"].values) == ["100", "200"]
    assert list(ds["a_km"].values) == [140000, 170000] and ds["a_km"].attrs["units"] == "km"
    assert list(ds["seed"].values) == [1, 2]
    assert list(ds["value_number"].values) == [100.0, 200.0]
    assert list(ds["value_impacts_omega0_over_omega"].values) == [100.0, 200.0]
    assert list(ds["q_H"].values) == [5.0, 5.0]
    assert ds["time"].attrs["units"] == "1" and ds["time"].values[-1] == pytest.approx(0.5)
    for name, (units, long_name) in analysis.RUN_SCALARS.items():
        assert ds[name].dims == ("value", "a_km", "seed"), name
        assert ds[name].attrs["units"] == units and ds[name].attrs["long_name"] == long_name, name
    assert ds["c_total"].attrs["units"] == "m s-1" and ds["wall_seconds"].attrs["units"] == "s"
    assert ds["ts_H_q"].dims == ("value", "a_km", "seed", "time") and ds["ts_H_q"].shape[-1] == 6
    assert ds["ts_c_total"].attrs["units"] == "m s-1"
    assert "ts_toomre_q" not in ds  # only the experiment's time series
    assert ds["mean_renyi"].dims == ("value", "a_km", "seed", "renyi_grid", "renyi_q")
    assert list(ds["renyi_grid"].values) == [3, 4, 8] and list(ds["renyi_q"].values) == [2.0, 5.0]
    assert "size_bin" not in ds.sizes  # identical particles


def test_gather_values_and_attributes(gathered: xr.Dataset, run_files: list[Path]) -> None:
    ds = gathered
    filled = {("100", 140000, 1): run_files[0], ("200", 170000, 2): run_files[1]}
    for (label, a_km, seed), path in filled.items():
        point = {"value": label, "a_km": a_km, "seed": seed}
        with xr.open_dataset(path) as run_ds:
            run_ds = run_ds.load()
        assert str(ds["source"].sel(point).values) == str(path)
        for name in ("accreted_2", "T_acc", "mean_H_q"):
            assert same(float(ds[name].sel(point)), float(run_ds[name].values)), name
        assert float(ds["L"].sel(point)) == float(run_ds["derived_L"].values)
        assert float(ds["wall_seconds"].sel(point)) == run_ds.attrs["wall_seconds"]
        np.testing.assert_array_equal(ds["ts_c_total"].sel(point).values, run_ds["c_total"].values)
        assert float(ds["c_total"].sel(point)) == pytest.approx(float(run_ds["c_total"].values[1:].mean()))
    # the 6 points without a run are NaN (and have no source)
    assert int(np.isfinite(ds["c_total"].values).sum()) == 2
    assert int(np.isfinite(ds["ts_H_q"].values).all(axis=-1).sum()) == 2
    assert sorted(str(s) for s in ds["source"].values.ravel() if s) == sorted(str(f) for f in run_files)
    assert ds.attrs["survey"] == "test survey" and ds.attrs["reduced"] == "half an orbit"
    assert ds.attrs["experiment"] == "omega0" and ds.attrs["dim"] == "omega0_over_omega"
    assert ds.attrs["description"] == "spring constant" and ds.attrs["n_runs"] == 2
    walls = 0.0
    for path in run_files:
        with xr.open_dataset(path) as run_ds:
            walls += float(run_ds.attrs["wall_seconds"])
    assert ds.attrs["cpu_hours"] == pytest.approx(walls / 3600)
    assert json.loads(ds.attrs["survey_json"])["label"] == "test survey"
    assert json.loads(ds.attrs["experiment_json"])["points"][1] == ["200", 170000, 2]
    for key in ("ringsim_version", "git_commit", "cpu"):
        assert ds.attrs[key] and ds.attrs[key] != "None", key


def test_gather_refuses_a_file_count_that_is_not_the_point_count(run_files: list[Path]) -> None:
    experiment = {"name": "standard", "dim": None, "timeseries": [], "values": [{"label": "all", "set": {}, "q_H": 5}]}
    experiment["points"] = [["all", 140000, 1], ["all", 140000, 2]]
    with pytest.raises(ValueError, match="1 run files for 2 points of experiment standard"):
        analysis.gather([str(run_files[0])], experiment, {"label": "x"})


def test_a_run_file_of_another_version_is_refused_before_its_measures_are_read(
    run_files: list[Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """0.2.0 counts an impact per approach where 0.1.0 counted every contact onset: a survey gathering a run file of
    another version (kept from before an upgrade) stops with the file and both versions named, in the gather, the
    onsets of a running survey and `ringsim summary` alike, instead of a KeyError or mixed measures."""
    import ringsim
    from ringsim import cli
    from ringsim.diagnostics import onsets

    old = tmp_path / "old.nc"
    with xr.open_dataset(run_files[0]) as ds:
        ds.load().drop_vars("contact_rate").assign_attrs(ringsim_version="0.1.0").to_netcdf(old)
    expected = f"run file {old} was written by ringsim 0.1.0, this is {ringsim.__version__}"
    experiment = {"name": "standard", "dim": None, "timeseries": [], "values": [{"label": "all", "set": {}, "q_H": 5}]}
    experiment["points"] = [["all", 140000, 1]]
    with pytest.raises(ValueError, match=expected):
        analysis.gather([str(old)], experiment, {"label": "x"})
    with pytest.raises(ValueError, match=expected):
        onsets.from_runs([old], "standard", "all", "x", "partial")
    assert cli.main(["summary", str(old), "-o", str(tmp_path / "s.csv")]) == 2
    err = capsys.readouterr().err
    assert expected in err and "remove the file and run again" in err and "Traceback" not in err
    assert not (tmp_path / "s.csv").exists()


def test_analyse_on_the_gathered_dataset(gathered: xr.Dataset) -> None:
    out = analysis.analyse(gathered, {"samples": 20, "confidence": 0.68, "seed": 1})
    assert out["n_seeds"].dims == ("value", "a_km")
    assert out["n_seeds"].values.tolist() == [[1.0, 0.0], [0.0, 1.0]]
    assert out["begins_km"].dims == ("value",) and out["begins_km"].attrs["units"] == "km"
    assert out.attrs["survey"] == "test survey"


def test_accretion_deviation_against_hand_values() -> None:
    # "ref" ran 4 seeds at 3 distances, accreting 0, 2, 4; "other" 4 seeds at the first two only, accreting 3, 2.
    nan = math.nan
    ds = xr.Dataset(
        {
            "n_seeds": (("value", "a_km"), [[4.0, 4.0, 4.0], [4.0, 4.0, nan]]),
            "p_accreted_2": (("value", "a_km"), [[0.0, 0.5, 1.0], [0.75, 0.5, nan]]),
            "cpu_hours": (("value", "a_km"), [[0.01, 0.01, 0.01], [0.01, 0.02, nan]]),
            "begins_km": (("value",), [140000.0, 130000.0]),
        },
        coords={"value": ["ref", "other"], "a_km": [130000, 140000, 150000]},
    )
    ref, other = analysis.accretion_deviation(ds, "ref")
    assert ref["reference"] and ref["outcome_deviation"] == 0.0 and ref["min_fisher_p"] == 1.0
    assert (ref["distances"], ref["runs"], ref["cost_ratio"]) == (3, 12, 1.0)
    assert ref["cpu_seconds_per_run"] == pytest.approx(9.0)  # 0.03 h over 12 runs
    assert (other["distances"], other["runs"]) == (2, 8)
    assert other["outcome_deviation"] == pytest.approx(0.375)  # (|0.75 - 0| + |0.5 - 0.5|) / 2
    # 3 of 4 against 0 of 4: two-sided Fisher p = (C(4,3) + C(4,3)) / C(8,3) = 8/56 (the 2-of-4 tie gives 1)
    assert other["min_fisher_p"] == pytest.approx(1.0 / 7.0)
    assert other["begins_shift_km"] == -10000.0
    assert other["cpu_seconds_per_run"] == pytest.approx(13.5) and other["cost_ratio"] == pytest.approx(1.5)
    with pytest.raises(ValueError, match="reference value 'best' is not allowed"):
        analysis.accretion_deviation(ds, "best")
    # No steady-state distance asked for, or one the experiment did not run: no c_total comparison
    assert math.isnan(other["c_total_deviation"]) and math.isnan(other["c_total_p"])


def test_steady_state_deviation_is_welchs_test() -> None:
    """The c_total comparison at the steady-state distance against scipy's Welch test from the same summary (seed
    mean, standard error, number of seeds); a value with one seed there, or absent, is not compared."""
    from scipy import stats

    nan = math.nan
    ds = xr.Dataset(
        {
            "n_seeds": (("value", "a_km"), [[5.0, 5.0], [3.0, 3.0], [1.0, 4.0]]),
            "p_accreted_2": (("value", "a_km"), [[0.0, 0.2], [0.0, 0.0], [0.0, 0.25]]),
            "cpu_hours": (("value", "a_km"), [[0.01, 0.01], [0.01, 0.01], [0.01, 0.01]]),
            "begins_km": (("value",), [140000.0, nan, 140000.0]),
            "c_total": (("value", "a_km"), [[0.0040, 0.0050], [0.0046, 0.0051], [0.0041, 0.0052]]),
            "c_total_sem": (("value", "a_km"), [[0.0001, 0.0002], [0.0003, 0.0001], [0.0, 0.0001]]),
        },
        coords={"value": ["ref", "other", "single"], "a_km": [130000, 140000]},
    )
    ref, other, single = analysis.accretion_deviation(ds, "ref", steady_a_km=130000)
    assert (ref["c_total_deviation"], ref["c_total_deviation_se"], ref["c_total_p"]) == (0.0, 0.0, 1.0)
    assert other["c_total_deviation"] == pytest.approx(0.15)  # 0.0046 / 0.0040 − 1
    assert other["c_total_deviation_se"] == pytest.approx(math.hypot(0.0001, 0.0003) / 0.0040)
    want = stats.ttest_ind_from_stats(
        0.0046, 0.0003 * math.sqrt(3), 3, 0.0040, 0.0001 * math.sqrt(5), 5, equal_var=False
    ).pvalue
    assert other["c_total_p"] == pytest.approx(want, rel=1e-9) and 0.0 < want < 1.0
    assert math.isnan(single["c_total_deviation"]) and math.isnan(single["c_total_p"])
    assert math.isnan(analysis.accretion_deviation(ds, "ref", steady_a_km=150000)[1]["c_total_p"])


def test_impacts_per_orbit_by_size_count_each_particle_of_a_pair() -> None:
    """6 small and 6 large particles, impacts after the discard over 2 orbits: 3 small-small, 4 small-large, 1
    large-large. A small particle takes part in 2·3/6 impacts with small ones and 4/6 with large ones (per 2 orbits),
    a large one in 4/6 with small and 2·1/6 with large; weighted by the bins they add up to the 2·8/12 impacts per
    particle of the whole layer."""
    rng = np.random.default_rng(3)
    n, edges = 12, np.array([0.5, 1.0, 2.0])
    radii = np.r_[np.full(6, 0.7), np.full(6, 1.5)]
    count = np.array([[3.0, 4.0], [4.0, 1.0]])  # symmetric, each impact once (diagnostics.impact_speed_table)
    pos, vel = rng.uniform(-20, 20, (1, n, 3)), rng.normal(0, 1e-3, (1, n, 3))
    ds = xr.Dataset(
        {
            "size_bin_edges": ("size_bin_edge", edges),
            "radius": ("particle", radii),
            "mass": ("particle", 900 * 4 / 3 * np.pi * radii**3),
            "c_total_by_size": (("time", "size_bin"), np.ones((3, 2))),
            "impact_count_by_size": (("size_bin", "size_bin_other"), count),
            "contact_count_by_size": (("size_bin", "size_bin_other"), 3 * count),
            "impact_speed_by_size": (("size_bin", "size_bin_other"), np.full((2, 2), 1e-3)),
            "impact_relative_speed_by_size": (("size_bin", "size_bin_other"), np.full((2, 2), 2e-3)),
            "derived_L": 50.0,
            "derived_Omega": 1.5e-4,
            "derived_period": 2 * np.pi / 1.5e-4,
            **{c: (("snapshot", "particle"), pos[..., k]) for k, c in enumerate("xyz")},
            **{c: (("snapshot", "particle"), vel[..., k]) for k, c in enumerate(("vx", "vy", "vz"))},
        },
        coords={"snapshot": [2.0]},
    )
    post = np.array([False, True, True])
    out = analysis._by_size(ds, post, discard=2.0, orbits=4.0)
    expected = np.array([[2 * 3 / 6, 4 / 6], [4 / 6, 2 * 1 / 6]]) / 2.0
    np.testing.assert_allclose(out["impacts_per_orbit_by_size"], expected, rtol=1e-12)
    np.testing.assert_allclose(out["contacts_per_orbit_by_size"], 3 * expected, rtol=1e-12)
    per_particle = (out["impacts_per_orbit_by_size"].sum(axis=1) * out["n_by_size"]).sum() / n
    assert per_particle == pytest.approx(2 * 8 / 12 / 2.0, rel=1e-12)

"""Method 1 of the accretion analysis applied to a run file's snapshots alone (every 2 orbits, the paper's spacing)
instead of the 0.1-orbit samples the runner tracks clumps at: for link gaps of 3, 5 and 10 % of r_i + r_j and
clumps of 10, 20 and 40 members, whether a clump keeps half of its members from one snapshot to the next after the
discarded start (docs/table2.md, "The dense rows: convergence at tau = 0.5"). One JSON line per file:

    python reports/checks/snapshot_detection.py RUN.nc ...
"""

from __future__ import annotations

import json
import sys

import numpy as np
import xarray as xr

from ringsim.diagnostics import measures as D


def snapshot_detection(path: str) -> dict[str, object]:
    with xr.open_dataset(path) as ds:
        ds = ds.load()
    L, omega, period = float(ds["derived_L"]), float(ds["derived_Omega"]), float(ds["derived_period"])
    times = ds["snapshot"].values.astype(float)
    radii = ds["radius"].values
    discard = float(ds.attrs["discard_orbits"])
    row: dict[str, object] = {"file": path, "accreted_2": float(ds["accreted_2"])}
    for link in (0.03, 0.05, 0.10):
        for n_min in (10, 20, 40):
            labels = []
            for s, t in enumerate(times):
                pos = np.stack([ds[c].values[s] for c in "xyz"], axis=1)
                vel = np.stack([ds[c].values[s] for c in ("vx", "vy", "vz")], axis=1)
                box = D.Box.at(L, omega, t * period)
                labels.append(D.find_clumps(pos, vel, radii, box, link, n_min).labels)
            zeros = np.zeros(len(times))
            found = D.accretion_summary(times, np.array(labels), zeros, zeros, discard, n_min=n_min)
            row[f"snapshots_link{link:g}_n{n_min}"] = found["accreted_2"]
    return row


if __name__ == "__main__":
    for name in sys.argv[1:]:
        print(json.dumps(snapshot_detection(name)), flush=True)

"""The refined survey against the fixed grid on the same seeds, from real runs: reads the per-run onsets of both
(results/onsets/standard.csv of each configuration, `ringsim.diagnostics.onsets`), prints per distance the seeds
accreting of each, where accretion begins and becomes continuous in each (with bootstrap intervals) and the runs
and core-hours each spent (docs/table2.md, "The refinement against the fixed grid"). One JSON object:

    python reports/checks/adaptive_vs_fixed.py ADAPTIVE.csv FIXED.csv
"""

from __future__ import annotations

import json
import sys

from ringsim.diagnostics import onsets


def compare(adaptive_csv: str, fixed_csv: str) -> dict[str, object]:
    out: dict[str, object] = {}
    tables = {"adaptive": onsets.read_csv(adaptive_csv), "fixed": onsets.read_csv(fixed_csv)}
    for name, table in tables.items():
        runs = table.select("standard", "all")
        out[name] = {
            "runs": len(runs),
            "distances": len({r["a_km"] for r in runs}),
            "core_hours": sum(r["wall_seconds"] for r in runs) / 3600,
            **onsets.distances(runs, 2000, 0.68, 1),
            "accreting": {str(f["a_km"]): f"{f['accreting']}/{f['seeds']}" for f in onsets.fractions(runs, 0.68)},
        }
    fixed_runs = {(r["a_km"], r["seed"]): r for r in tables["fixed"].select("standard", "all")}
    shared = [r for r in tables["adaptive"].select("standard", "all") if (r["a_km"], r["seed"]) in fixed_runs]
    out["same_outcome_on_shared_runs"] = all(
        r["accreted"] == fixed_runs[(r["a_km"], r["seed"])]["accreted"] for r in shared
    )
    out["shared_runs"] = len(shared)
    return out


if __name__ == "__main__":
    print(json.dumps(compare(sys.argv[1], sys.argv[2]), indent=1))

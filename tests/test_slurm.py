"""The survey on a real one-node SLURM cluster (Debian's slurm-wlm and munge, tests/slurm/cluster.sh), through
workflow/profiles/slurm: a tiny survey to its report and a single-rule rerun on a cluster without accounting (as
many small sites run), then the rerun again with slurmdbd and the executor's default status command (sacct).

Needs root and the packages; `.ci/run` installs them (`apt-get install slurm-wlm munge slurmdbd mariadb-server`),
elsewhere the tests are skipped. By hand: `python -m pytest -q tests/test_slurm.py` (about 5 minutes on 2 cores).
Every daemon a test starts is stopped when it ends, passed or not.
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest
import yaml

pytestmark = [pytest.mark.workflow, pytest.mark.slurm]

ROOT = Path(__file__).resolve().parents[1]
CLUSTER = ROOT / "tests" / "slurm" / "cluster.sh"
PROFILE = ROOT / "workflow" / "profiles" / "slurm"
SNAKEFILE = ROOT / "workflow" / "Snakefile"
RERUN = "results/runs/standard/a_km~140000/seed~01.nc"
ENV = {
    **{k: v for k, v in os.environ.items() if not k.startswith(("SLURM_", "RINGSIM_SLURM_"))},
    "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}",
}

NEEDS = ["munged", "slurmctld", "slurmd", "sbatch"]
if os.geteuid() != 0 or not all(shutil.which(c) for c in NEEDS) or Path("/etc/slurm/slurm.conf").exists():
    pytest.skip(
        "needs root, `apt-get install slurm-wlm munge` and no SLURM of the machine's own (.ci/run installs them)",
        allow_module_level=True,
    )


@contextlib.contextmanager
def cluster(accounting: bool = False) -> Iterator[None]:
    # not under pytest's tmp_path, which the munge and mysql users may not enter
    state = Path(tempfile.mkdtemp(prefix="ringsim-slurm-"))
    args = ["bash", str(CLUSTER), "start", str(state)] + (["--accounting"] if accounting else [])
    try:
        proc = subprocess.run(args, capture_output=True, text=True, timeout=180, check=False)
        assert proc.returncode == 0, proc.stdout + proc.stderr
        yield
    finally:
        subprocess.run(["bash", str(CLUSTER), "stop", str(state)], capture_output=True, timeout=120, check=False)
        left = list((state / "pid").glob("*.pid"))
        shutil.rmtree(state, ignore_errors=True)
        assert not left, f"daemons left running: {left}"


def snakemake(workdir: Path, *args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    cmd = [sys.executable, "-m", "snakemake", "-s", str(SNAKEFILE), "--directory", str(workdir)]
    cmd += ["--configfile", str(workdir / "tiny.yaml"), "--workflow-profile", str(PROFILE), *args]
    return subprocess.run(cmd, cwd=workdir, env=env or ENV, capture_output=True, text=True, timeout=900, check=False)


def submitted(text: str) -> list[str]:
    """The SLURM job ids Snakemake submitted, in order."""
    return re.findall(r"has been submitted with SLURM jobid (\d+)", text)


def scontrol_job(job_id: str) -> str:
    return subprocess.run(["scontrol", "show", "job", job_id], capture_output=True, text=True, check=True).stdout


@pytest.fixture(scope="module")
def workdir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A tiny survey: the smoke survey at one distance and one seed (19 runs, every table, figure and the report)."""
    path = tmp_path_factory.mktemp("slurm")
    tiny = yaml.safe_load((ROOT / "config" / "smoke.yaml").read_text(encoding="utf-8"))
    tiny.update(seeds=1, a_km=[140000], label="tiny SLURM survey")
    (path / "tiny.yaml").write_text(yaml.safe_dump(tiny, sort_keys=False), encoding="utf-8")
    return path


def test_survey_on_a_cluster_without_accounting(workdir: Path) -> None:
    with cluster():
        # sacct, the executor's default, sees no job here: refused before any submission, naming the remedy
        refused = snakemake(workdir)
        assert refused.returncode != 0
        text = refused.stdout + refused.stderr
        assert "keeps no accounting" in text and "--slurm-status-command squeue" in text, text[-3000:]
        assert not submitted(text) and not (workdir / "results" / "runs").exists()

        # the partition from the environment, without editing the profile
        site = {**ENV, "RINGSIM_SLURM_PARTITION": "other"}
        proc = snakemake(workdir, "--slurm-status-command", "squeue", env=site)
        text = proc.stdout + proc.stderr
        assert proc.returncode == 0, text[-5000:]
        assert (workdir / "results" / "report.html").stat().st_size > 100_000
        jobs = submitted(text)
        # batch jobs: the 19 simulations, the gathers, the two studies; tables, figures and the report run locally
        rules = re.findall(r"^(local)?rule (\w+):", text, re.M)
        batch = {name for local, name in rules if not local}
        assert batch == {"simulate", "gather", "bench", "accuracy_cost"}, rules
        assert {"analyse", "table", "figure", "report"} <= {name for local, name in rules if local}
        assert len(jobs) == sum(1 for local, _ in rules if not local)
        assert "Partition=other" in scontrol_job(jobs[0])

        # a single-rule rerun: one job, through SLURM, and nothing after it
        before = (workdir / RERUN).stat().st_mtime_ns
        proc = snakemake(workdir, RERUN, "--slurm-status-command", "squeue", "--forcerun", "simulate")
        text = proc.stdout + proc.stderr
        assert proc.returncode == 0, text[-5000:]
        assert len(submitted(text)) == 1 and (workdir / RERUN).stat().st_mtime_ns > before


def test_rerun_on_a_cluster_with_accounting(workdir: Path) -> None:
    if not (shutil.which("slurmdbd") and shutil.which("mariadbd")):
        pytest.skip("needs `apt-get install slurmdbd mariadb-server` (.ci/run installs them)")
    if not (workdir / RERUN).exists():
        pytest.skip("the survey of test_survey_on_a_cluster_without_accounting did not run")
    with cluster(accounting=True):
        for cmd in (
            ["sacctmgr", "-i", "add", "account", "ringsim", "cluster=ringsim-test"],
            ["sacctmgr", "-i", "add", "user", "root", "account=ringsim", "cluster=ringsim-test"],
        ):
            subprocess.run(cmd, capture_output=True, text=True, timeout=60, check=True)
        site = {**ENV, "RINGSIM_SLURM_ACCOUNT": "ringsim"}
        proc = snakemake(workdir, RERUN, "--forcerun", "simulate", env=site)  # the default status command: sacct
        text = proc.stdout + proc.stderr
        assert proc.returncode == 0, text[-5000:]
        [job] = submitted(text)
        sacct = subprocess.run(
            ["sacct", "-n", "-X", "-P", "-j", job, "-o", "Account,Partition,State"],
            capture_output=True,
            text=True,
            timeout=60,
            check=True,
        ).stdout.split()
        assert sacct == ["ringsim|debug|COMPLETED"], sacct

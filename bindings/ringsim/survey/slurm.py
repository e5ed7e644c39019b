"""What the survey checks of a SLURM cluster before it submits (workflow/Snakefile's onstart).

Snakemake's SLURM executor learns that a job ended by asking `sacct` (its default wherever the command exists) or
`squeue`. On a cluster without accounting (no slurmdbd, `AccountingStorageType=accounting_storage/none`, common on
small sites) `sacct` only answers "Slurm accounting storage is disabled": every job finishes and Snakemake waits
for ever without a word. `squeue` sees a job for `MinJobAge` seconds after it ends, so it works there when that is
long enough for the executor's status checks to see the end.
"""

from __future__ import annotations

import subprocess

# The executor trusts squeue only where a finished job stays in its answer for 3 first status-check intervals
# (its --slurm-init-seconds-before-status-checks), and falls back to sacct below that.
SQUEUE_INTERVALS = 3


def cluster_config() -> dict[str, str]:
    """`scontrol show config` as a dict (empty where scontrol does not answer)."""
    try:
        out = subprocess.run(
            ["scontrol", "show", "config"], capture_output=True, text=True, timeout=30, check=True
        ).stdout
    except (OSError, subprocess.SubprocessError):
        return {}
    config: dict[str, str] = {}
    for line in out.splitlines():
        key, sep, value = line.partition("=")
        if sep:
            config[key.strip()] = value.strip()
    return config


def _seconds(text: str) -> int | None:
    try:
        return int(text.split()[0])
    except (IndexError, ValueError):
        return None


def status_command_problem(status_command: str, config: dict[str, str], init_seconds: int = 40) -> str | None:
    """Why Snakemake would wait for ever on this cluster with `status_command`, and what to do; None where it
    will see its jobs end."""
    accounting = config.get("AccountingStorageType", "")
    if not accounting.endswith("/none"):
        return None  # sacct sees every job; or scontrol did not answer, and sbatch will say why
    min_job_age = _seconds(config.get("MinJobAge", ""))
    needed = SQUEUE_INTERVALS * init_seconds
    without = (
        f"this SLURM cluster keeps no accounting (AccountingStorageType = {accounting}), so 'sacct' cannot see any "
        "job and Snakemake would wait for ever"
    )
    if min_job_age is not None and min_job_age < needed:
        # the executor itself falls back from squeue to sacct here
        return (
            f"{without}; 'squeue' forgets a finished job after MinJobAge = {min_job_age} s, before the executor's "
            f"status check (it needs >= {needed} s, 3 x --slurm-init-seconds-before-status-checks): set "
            f"MinJobAge >= {needed} in slurm.conf, or enable accounting (slurmdbd)"
        )
    if status_command == "sacct":
        return f"{without}: run again with --slurm-status-command squeue"
    return None

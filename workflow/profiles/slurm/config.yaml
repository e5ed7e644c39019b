# Running the survey on a SLURM cluster (snakemake-executor-plugin-slurm, installed with ringsim[workflow]):
#   export RINGSIM_SLURM_ACCOUNT=mygroup RINGSIM_SLURM_PARTITION=cpu   # optional: the cluster's defaults otherwise
#   snakemake --configfile config/paper.yaml --workflow-profile workflow/profiles/slurm
# Snakemake runs on the login node and submits each simulation (and each experiment's gather) as a batch job; the
# rules that only tabulate and draw run beside it (workflow/Snakefile's localrules). The repository, its .venv and
# .snakemake/ must be on a file system the compute nodes share. Any entry here can be given on the command line
# instead (a list such as default-resources is replaced whole there: set account and partition by the variables).
executor: slurm             # submit every job through sbatch
jobs: 500                   # jobs queued or running at once: keeps the scheduler's queue reasonable
default-resources:
  # --account and --partition from the environment; unset or empty: the plugin's guess from your recent jobs and the
  # cluster's default partition (sinfo lists partitions, sacctmgr show assoc user=$USER your accounts)
  slurm_account: "__import__('os').environ.get('RINGSIM_SLURM_ACCOUNT', '')"
  slurm_partition: "__import__('os').environ.get('RINGSIM_SLURM_PARTITION', '')"
  mem_mb: 1000              # memory per job unless a rule asks for more (simulate estimates it from N and orbits)
  runtime: 60               # minutes per job unless a rule asks for more (simulate estimates it)
  cpus_per_task: 1          # every rule here is single-threaded
set-resources:
  gather:                   # reads all runs of one experiment: memory grows with runs x time samples
    mem_mb: 8000
    runtime: 60
  bench:                    # timings: ask for the whole node's attention on one core
    slurm_extra: "'--exclusive'"
local-cores: 1              # the rules run beside Snakemake (localrules): one at a time on the login node
retries: 1                  # run a job once more if the node fails; a resumed run continues from its checkpoint
rerun-incomplete: true      # a job killed by its time limit is run again, resuming from its checkpoint
keep-going: true            # a failed run does not stop the rest of the survey
latency-wait: 60            # seconds for outputs to appear on the cluster's shared file system
max-jobs-per-second: 10     # sbatch submissions per second
max-status-checks-per-second: 1  # squeue/sacct queries per second (one query covers every job): gentle
slurm-init-seconds-before-status-checks: 15  # first check 15 s after a submission (plugin default 40), then +10 s
                            # per check that finds nothing finished, up to 180 s
# Without accounting (no slurmdbd: `sacct` says "accounting storage is disabled") add --slurm-status-command squeue;
# the survey stops before submitting if it finds the status command cannot see the jobs (ringsim.survey.slurm).
printshellcmds: true

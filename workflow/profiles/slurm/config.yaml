# Running the full survey on a SLURM cluster (snakemake-executor-plugin-slurm):
#   pip install snakemake-executor-plugin-slurm
#   snakemake --configfile config/paper.yaml --workflow-profile workflow/profiles/slurm
# Snakemake itself runs on the login node and submits one batch job per rule job. Edit the account and
# partition to your site's names (sinfo lists partitions, sacctmgr show assoc your accounts).
executor: slurm             # submit every job through sbatch
jobs: 500                   # jobs queued or running at once: keeps the scheduler's queue reasonable
default-resources:
  slurm_account: "ringsim"  # the account charged for the CPU-hours (your group's --account)
  slurm_partition: "compute"  # the partition for single-core CPU jobs (your site's --partition)
  mem_mb: 1000              # memory per job unless a rule asks for more (simulate estimates it from N and orbits)
  runtime: 60               # minutes per job unless a rule asks for more (simulate estimates it)
  cpus_per_task: 1          # every rule here is single-threaded
set-resources:
  gather:                   # reads all runs of one experiment: memory grows with runs x time samples
    mem_mb: 8000
    runtime: 60
  report:                   # embeds every figure in one HTML file
    mem_mb: 4000
  bench:                    # timings: ask for the whole node's attention on one core
    slurm_extra: "'--exclusive'"
local-cores: 1              # jobs Snakemake runs itself on the login node (none here but the dry planning)
retries: 1                  # run a job once more if the node fails; a resumed run continues from its checkpoint
rerun-incomplete: true      # a job killed by its time limit is run again, resuming from its checkpoint
keep-going: true            # a failed run does not stop the rest of the survey
latency-wait: 60            # seconds for outputs to appear on the cluster's shared file system
max-jobs-per-second: 10     # sbatch submissions per second
max-status-checks-per-second: 1  # squeue/sacct queries per second: be gentle with the scheduler
printshellcmds: true

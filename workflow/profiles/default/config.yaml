# Snakemake's defaults for this workflow on one machine (a laptop or a workstation); Snakemake reads this
# file by itself when it runs from the repository root. Command-line options win over these.
cores: all                  # one single-threaded run per core
rerun-incomplete: true      # a job interrupted by Ctrl-C or a crash is run again (its checkpoint resumes it)
keep-going: true            # one failed run does not stop the others; the report waits for all
printshellcmds: true
show-failed-logs: true      # print the log of a failed rule
latency-wait: 5             # seconds to wait for outputs on slow file systems

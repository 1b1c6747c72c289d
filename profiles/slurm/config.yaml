# SLURM through snakemake-executor-plugin-slurm (pip install -e ".[cluster]"):
#
#   export SLURM_ACCOUNT=<account> SLURM_PARTITION=<partition>
#   snakemake --workflow-profile profiles/slurm all --config scale=paper
#
# Every job is an sbatch job with the resources below; `threads` becomes --cpus-per-task and
# `runtime` (minutes) --time. Each training rule sets its own runtime from the cost model in
# mpac/report/cost.py (twice the estimate on one core of the project's 2-core machine, plus 10
# minutes); override a rule's runtime here if your cores are slower. Tables and figures run on
# the submitting node (localrule). See docs/WORKFLOW.md.
executor: slurm
jobs: 150                      # at most this many jobs queued or running at once
rerun-triggers: [params, software-env]   # as profiles/default: a committed cache counts as done
rerun-incomplete: true
keep-going: true
latency-wait: 60               # shared file systems are slow to show new files
show-failed-logs: true
max-status-checks-per-second: 1
default-resources:
  slurm_account: $SLURM_ACCOUNT
  slurm_partition: $SLURM_PARTITION
  mem_mb: 2000
  runtime: 60
set-threads:
  train_atari: 2               # the 16 ALE envs step in a thread pool; torch gets the same threads
  expert: 2
set-resources:
  train_classic:
    mem_mb: 2000
  train_atari:
    mem_mb: 8000
    # on a GPU partition: run with --config device=cuda and uncomment
    # slurm_extra: "'--gres=gpu:1'"
  expert:
    mem_mb: 8000
  demos:
    mem_mb: 8000
    runtime: 60

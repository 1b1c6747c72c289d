# SLURM through snakemake-executor-plugin-slurm (pip install -e ".[cluster]"):
#
#   export SLURM_ACCOUNT=<account> SLURM_PARTITION=<partition>
#   snakemake --workflow-profile profiles/slurm all --config scale=paper
#
# Every job is an sbatch job with the resources below; `threads` becomes --cpus-per-task and
# `runtime` (minutes) --time. The training rule sets each job's runtime from the cost model in
# mpac/plan/cost.py (twice the estimate on one core of the project's 2-core machine, plus 10
# minutes); override a rule's runtime here if your cores are slower. Tables and figures run on
# the submitting node (localrule). See docs/WORKFLOW.md.
executor: slurm
jobs: 150                      # at most this many jobs queued or running at once
# Snakemake caps every job's threads at --cores, cluster jobs included: without this a dry run
# (and the jobs) show threads=1 whatever set-threads says. Local jobs (tables, figures) use it too.
cores: 8
rerun-triggers: [params, software-env]   # as profiles/default: a committed cache counts as done
rerun-incomplete: true
keep-going: true
latency-wait: 60               # shared file systems are slow to show new files
show-failed-logs: true
max-status-checks-per-second: 1
default-resources:
  slurm_account: $SLURM_ACCOUNT
  slurm_partition: $SLURM_PARTITION
  mem_mb: 1000
  disk_mb: 1000
  runtime: 60
# Memory and disk come from the rules, by env kind, from measured peaks (workflow/rules/
# common.smk: MEM_MB, DISK_MB): 1 GB and 100 MB for classic control, 2 GB and 500 MB for ALE.
# The dry run prints runtime in minutes; `python -m mpac.plan.cost --scale paper` sums the plan
# (jobs, core-hours, the largest job).
set-threads:
  # The 16 ALE envs step in a thread pool and torch gets the same threads; a classic-control run
  # gets 2 as well (one rule trains both kinds; --set-threads takes one number per rule).
  train: 2
  expert: 2
set-resources:
  # on a GPU partition: run with --config device=cuda and uncomment
  # train:
  #   slurm_extra: "'--gres=gpu:1'"
  demos:
    runtime: 60

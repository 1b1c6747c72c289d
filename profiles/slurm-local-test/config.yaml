# Snakemake profile for the throw-away single-node SLURM of cluster/slurm_local.sh (used by
# tests/test_slurm_cluster.py). Not for a real cluster: use profiles/slurm there.
#   . <(cluster/slurm_local.sh env)   # SLURM_CONF for sbatch/squeue/scancel
#   snakemake table1 --config scale=smoke --workflow-profile profiles/slurm-local-test
executor: slurm
# Two 1-core jobs run at once on the 2-CPU node; a few more wait in SLURM's queue so the node
# never idles between Snakemake's status checks.
jobs: 4
# As profiles/default (see why there): cached runs count as done; a job cancelled midway leaves
# its outputs marked incomplete and the rerun redoes it; one failure does not stop the others.
rerun-triggers: [params, software-env]
rerun-incomplete: true
keep-going: true
show-failed-logs: true
# Job outputs are local, but the jobstep and Snakemake's check race on a busy machine.
latency-wait: 30
# The test cancels a job and wants Snakemake to report it, not to resubmit it.
retries: 0
printshellcmds: true
# There is no accounting (no slurmdbd): sacct exists but knows no jobs, and the plugin would
# wait forever. squeue keeps finished jobs for MinJobAge=300 s, enough for squeue-based status.
slurm-status-command: squeue
# First status check after 5 s, not the plugin's 40 s: smoke jobs take ~20 s. The plugin only
# honours squeue while MinJobAge >= 3 x this value.
slurm-init-seconds-before-status-checks: 5
slurm-keep-successful-logs: false
default-resources:
  # Any names do: without accounting SLURM does not validate the account.
  slurm_partition: local
  slurm_account: mpac
  # Within the node's RealMemory=8000 (memory is not a consumable resource with CR_Core).
  mem_mb: 1000
  runtime: 30

# The workflow profile for local runs; Snakemake reads it by itself (profiles/default).
#
# Rerun triggers: only a change in a job's params (for a run: every mpac.train override that
# determines its result; for a table or figure: its seeds and budget) or software stack reruns a
# job that has its outputs. Not mtime: a fresh `git clone` sets arbitrary mtimes, and the committed
# runs must count as done. Not input: a finished run drops its (uncommitted) demonstration file
# from its inputs (workflow/rules/common.smk), which would read as a changed input. Not code: an
# edit to a rule's shell line must not retrain every run. Force a rerun with --forcerun=<rule>
# or by deleting a run's folder.
rerun-triggers: [params, software-env]
rerun-incomplete: true
keep-going: true
show-failed-logs: true
latency-wait: 5

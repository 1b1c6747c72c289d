"""What the workflow runs: sweeps, cells, budgets, run folders and what a run costs.

Below the report (:mod:`mpac.report` reads what is planned here) and above the run config:

- :mod:`mpac.plan.sweeps` reads ``sweeps/*.yaml`` into the cells (env, variant, seed) that the
  Snakemake workflow trains, checks every name against its registry, and gives each cell its
  ``mpac.train`` overrides, with the budget of its env's config.
- :mod:`mpac.plan.layout` is where a run, an expert and a demonstration file live.
- :mod:`mpac.plan.cost` estimates how long a run takes (the SLURM ``runtime`` of each job).
"""

# mpac.train: python -m mpac.train env=<name> algo=<a2c|mpac> preferences=[...] seed=<s> scale=<...>
defaults:
  - env: cartpole
  - algo: mpac
  - preferences: []  # set by the algo's default_preferences unless given
  - _self_

seed: 0
# smoke | small | medium | paper: picks the budget in env.budgets (override budget.* to set one by hand)
scale: small
budget:
  epochs: ${env.budgets.${scale}.epochs}
  steps_per_epoch: ${env.budgets.${scale}.steps_per_epoch}  # steps of all parallel envs at once
  eval_episodes: ${env.budgets.${scale}.eval_episodes}
  eval_max_steps: ${env.budgets.${scale}.eval_max_steps}  # an unfinished eval episode scores its partial return
run_dir: runs/${env.name}/${algo.name}/seed${seed}
device: auto  # auto | cpu | cuda
threads: 1  # torch threads (and ALE env threads); the workflow sets it from a job's threads
precision: ${env.precision}  # auto | fp32 | bf16 (autocast for acting and the update); the env's default
eval:
  greedy: false  # the paper does not say; we sample from the policy
demos: null  # a demonstration file, for the reference and gail preferences
progress: auto  # auto (a bar on a terminal, log lines otherwise) | bar | log | none
logger: [csv]  # add tensorboard and/or wandb (offline) to mirror metrics.csv; see mpac/tracking.py

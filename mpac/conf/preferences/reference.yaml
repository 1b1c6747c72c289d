reference:
  threshold: 0.1  # paper appendix: "Behavior Cloning Threshold", both domains
  dropout: 0.2  # paper appendix, both domains
  # classic control: a separate 2x512 MLP cloned before the run (not given by the paper)
  bc_epochs: 20
  bc_batch_size: 256
  bc_lr: 1.0e-3
  # ALE: a BC head on the shared 512 features, one demonstration batch per update
  demo_batch_size: null  # null = the rollout's n_steps * num_envs
  bc_coef: 1.0

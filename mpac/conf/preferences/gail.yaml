gail:
  threshold: 0.1  # paper appendix: "GAIL Threshold", both domains
  reward: neg_log_one_minus_d  # r = -log(1 - D(s, a)); or log_d (log D), logit (log D - log(1 - D))
  disc_lr: 3.0e-4  # Adam; not given by the paper
  disc_steps: 1  # BCE steps on the discriminator per update
  demo_batch_size: null  # demonstrated (s, a) per update; null = the rollout's n_steps * num_envs
  value_coef: 0.5  # weight of V_gail's squared error, as the task value's
  violation: signed  # d = -log pi(a|s) * A_gail, the paper's; positive: * max(A_gail, 0) (CHOICES.md)

entropy:
  threshold: ${env.hparams.entropy_threshold}  # paper: 2.0 classic control, 1.5 ALE

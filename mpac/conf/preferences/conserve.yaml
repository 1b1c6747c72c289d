conserve:
  threshold: 0.03
  eta: 0.01  # Polyak rate of the previous policy; not given by the paper

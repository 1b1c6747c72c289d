torque:
  # the mean |torque| (Pendulum-v1: at most 2) the policy may spend; a uniform policy over the
  # 11 torque bins spends 12/11 = 1.09
  threshold: 1.0

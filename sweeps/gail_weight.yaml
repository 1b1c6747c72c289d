# GAIL's constraint at fixed weights (ours): M-PAC with GAIL alone on Pendulum at the paper's
# budget, lambda_GAIL held at 0, 0.1, 1, 10 and 100 (a PID update with no gains is lambda_init,
# fixed). Whether any weight meets the constraint: the robustness study's PID reading winds
# lambda_GAIL up to hundreds while its violation rises (paper/REPRODUCTION.md, "Do the
# constraints hold?").
artefact: gail_weight
title: "GAIL's constraint at fixed weights: M-PAC (GAIL) on Pendulum, lambda_GAIL held fixed"
kind: curves
reproduce_at: paper
envs: [pendulum]
variants:
  - id: mpac-gail-lam0
    label: "M-PAC (GAIL), lambda 0"
    algo: mpac
    preferences: [gail]
    overrides: [algo.multiplier=pid, algo.pid.kp=0, algo.pid.ki=0, algo.lambda_init=0]
  - id: mpac-gail-lam1e-1
    label: "M-PAC (GAIL), lambda 0.1"
    algo: mpac
    preferences: [gail]
    overrides: [algo.multiplier=pid, algo.pid.kp=0, algo.pid.ki=0, algo.lambda_init=0.1]
  - id: mpac-gail-lam1
    label: "M-PAC (GAIL), lambda 1"
    algo: mpac
    preferences: [gail]
    overrides: [algo.multiplier=pid, algo.pid.kp=0, algo.pid.ki=0, algo.lambda_init=1]
  - id: mpac-gail-lam10
    label: "M-PAC (GAIL), lambda 10"
    algo: mpac
    preferences: [gail]
    overrides: [algo.multiplier=pid, algo.pid.kp=0, algo.pid.ki=0, algo.lambda_init=10]
  - id: mpac-gail-lam100
    label: "M-PAC (GAIL), lambda 100"
    algo: mpac
    preferences: [gail]
    overrides: [algo.multiplier=pid, algo.pid.kp=0, algo.pid.ki=0, algo.lambda_init=100]
seeds: {paper: 0-4, medium: 0-4, small: 0-4, smoke: 0}

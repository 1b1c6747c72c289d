# The arms with GAIL under PID multipliers, GAIL's lambda capped (ours): GAIL is met at no fixed
# weight (sweeps/gail_weight.yaml), so under PID its lambda winds up to hundreds and the other
# constraints of its arms go unmet (paper/REPRODUCTION.md, "Do the constraints hold?"). Capped
# at 1, the weight at which GAIL came closest to its threshold in that sweep (clamping
# anti-windup), whether the others are held. M-PAC without entropy is left out: its entropy
# lambda stays 0, so its runs are M-PAC (all four)'s seed for seed under both updates.
artefact: gail_capped
title: "The arms with GAIL under PID multipliers, lambda_GAIL capped at 1"
kind: curves
reproduce_at: paper
envs: [pendulum]
variants:
  - id: mpac-all-pid-gail-cap1
    label: "M-PAC (all four), PID, lambda_GAIL capped at 1"
    algo: mpac
    preferences: [entropy, conserve, reference, gail]
    overrides: &capped [algo.multiplier=pid, algo.pid.lambda_max.gail=1]
  - id: mpac-all-no-conserve-pid-gail-cap1
    label: "M-PAC without conserve, PID, lambda_GAIL capped at 1"
    algo: mpac
    preferences: [entropy, reference, gail]
    overrides: *capped
  - id: mpac-all-no-reference-pid-gail-cap1
    label: "M-PAC without reference, PID, lambda_GAIL capped at 1"
    algo: mpac
    preferences: [entropy, conserve, gail]
    overrides: *capped
seeds: {paper: 0-4, medium: 0-4, small: 0-4, smoke: 0}

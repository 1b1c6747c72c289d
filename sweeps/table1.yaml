# Table 1 of the paper: final score on seven ALE games, A2C against M-PAC (entropy + conserve).
# PPO (and the PPO paper's A2C) are quoted from paper/published_table1.csv, not rerun.
# A cell is (env, variant id, seed): Fig. 4 names the same ids, so its runs are these runs.
artefact: table1
title: "Table 1: Comparison on ALE (final evaluation score)"
kind: table
reproduce_at: small  # 140 runs x 10M steps do not fit a laptop; see docs/WORKFLOW.md
envs: [ms_pacman, beam_rider, breakout, pong, seaquest, space_invaders, qbert]
variants:
  - {id: a2c, label: A2C, algo: a2c}
  - {id: mpac, label: M-PAC, algo: mpac, preferences: [entropy, conserve]}
seeds: {paper: 0-9, medium: 0-9, small: 0-9, smoke: 0-2}
# Budgets are the env's (mpac/conf/env/_atari.yaml): the paper's 100 x 6250 x 16 = 10M agent steps
# (40M frames); small sized so that `snakemake --cores 2 all` fits 8 hours on 2 cores.

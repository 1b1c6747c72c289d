# Fig. 3: benefit of demonstrations on Ms. Pac-Man. M-PAC (entropy + conserve) is the Table 1 cell;
# the demonstration variant adds the reference (behaviour cloning) and GAIL preferences.
artefact: fig3
title: "Fig. 3: Benefit of demonstrations, M-PAC on Ms. Pac-Man"
kind: curves
reproduce_at: small  # 140 runs x 10M steps do not fit a laptop; see docs/WORKFLOW.md
envs: [ms_pacman]
variants:
  - {id: mpac, label: "M-PAC (no demonstrations)", algo: mpac, preferences: [entropy, conserve]}
  - id: mpac-all
    label: "M-PAC + demonstrations (reference, GAIL)"
    algo: mpac
    preferences: [entropy, conserve, reference, gail]
seeds: {paper: 0-9, medium: 0-9, small: 0-9, smoke: 0-2}

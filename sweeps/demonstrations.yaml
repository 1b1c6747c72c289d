# Not an artefact: how each env's demonstrations are made, for the variants with reference/gail.
# Chain: an A2C expert (python -m mpac.expert) -> its demonstrations (python -m mpac.demos) -> runs.
# One expert and one demonstration file per env and scale, shared by every seed, as in the paper
# ("a pre-trained policy trained using A2C" for Pendulum; six episodes for Ms. Pac-Man).
# Seeds: 999999, which no sweep runs (seeds 0-9), so an expert is never a run of a compared arm
# (with seed 0 at the env's budget the Pendulum expert was the A2C seed-0 run itself).
envs:
  pendulum:
    expert:
      seed: 999999
      # any mpac.train override that makes a better expert (the paper's scored about -195)
      overrides: []
      # budgets: what the expert changes in the env's budget at a scale. At the paper's budget
      # (100 epochs) its demonstrations averaged -333 (seed 0), at 200 epochs -247, at 300
      # -223 (seed 999999): 300 is the closest to the paper's -195 (paper/DEMONSTRATIONS.md)
      budgets:
        paper: {epochs: 300}
    demos:
      seed: 999999
      size:
        paper: {transitions: 10000}
        medium: {transitions: 10000}
        small: {transitions: 10000}
        smoke: {transitions: 1000}
  ms_pacman:
    expert:
      seed: 999999
      overrides: []
      # The paper's demonstrations were a non-expert person's; ours are an A2C agent's, trained
      # long enough to play clearly better than M-PAC does without demonstrations at that scale
      # (the 160k-step expert scored 458, below M-PAC's 558 at small).
      # budgets: what the expert changes in the env's budget (mpac/conf/env/_atari.yaml) at a
      # scale: 2M agent steps at small and medium (public A2C logs: about 900 by 2M steps)
      budgets:
        small: {epochs: 50, steps_per_epoch: 2500, eval_episodes: 10}
        medium: {epochs: 50, steps_per_epoch: 2500, eval_episodes: 10}
    demos:
      seed: 999999
      size:
        paper: {episodes: 6}
        medium: {episodes: 6}
        small: {episodes: 6}
        smoke: {episodes: 1, max_steps: 200}

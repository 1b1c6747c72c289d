# ALE: the paper's appendix. 100 epochs x 6250 steps x 16 envs = 10M agent steps = 40M frames.
kind: atari
network: cnn
shared_trunk: true  # actor and critic on one trunk; false: two trunks, as SB3 builds them
num_envs: 16
# auto: bf16 autocast (channels-last) for the Nature CNN, acting and update, where the CPU computes
# bf16 natively, fp32 elsewhere (there bf16 is emulated and several times slower);
# results/bench/precision_ale.md shows no detectable difference between the two (10 seeds,
# Ms. Pac-Man and Seaquest, small budget). Force one with precision=fp32 or precision=bf16.
precision: auto
# 2 steps one half of the envs while acting for the other (mpac.envs.atari); 1 until it measures
# faster: on the shared 2 cores (results/bench/throughput_pong.md) two groups were slower
env_groups: 1
hparams:
  lr: 7.0e-4
  entropy_coef: 0.01
  entropy_threshold: 1.5
  reward_scale: 1.0  # rewards are clipped to their sign already
budgets:
  paper: {epochs: 100, steps_per_epoch: 6250, eval_episodes: 20, eval_max_steps: 27000}
  # medium: 1M agent steps, where public A2C logs show the first clear gains on Seaquest and
  # Ms. Pac-Man; an evaluation every epoch, 100 points of a curve; cost in docs/WORKFLOW.md
  medium: {epochs: 100, steps_per_epoch: 625, eval_episodes: 5, eval_max_steps: 4500}
  small: {epochs: 6, steps_per_epoch: 400, eval_episodes: 3, eval_max_steps: 4500}  # sized in docs/WORKFLOW.md
  smoke: {epochs: 2, steps_per_epoch: 10, eval_episodes: 2, eval_max_steps: 100}

# The robustness study's readings (loaded by mpac/report/study.py): each names the mpac.train
# overrides that make it, which baseline variants it changes (alters: algos or preferences), the
# claims it re-evaluates, and for each baseline variant those claims read and it changes, the group
# of runs that carries it (runs: artefact/variant[/env]); kept: variants it changes yet reads as they
# are, and why; scope: why the other claims are not re-evaluated under it.
- id: split-unscaled
  label: (a) split networks, reward x1
  change: 'separate actor and critic networks of the same architecture (as Stable-Baselines3 builds
    them), and Pendulum''s reward unscaled (ours: one shared trunk, reward x 0.1)'
  why: reward x 0.1 was chosen because our shared-trunk A2C did not learn unscaled; with its own critic,
    A2C (and so every comparison against it) may learn differently
  overrides: [env.shared_trunk=false, env.hparams.reward_scale=1]
  alters: [a2c, mpac]
  claims: [1, 2, 3, 6]
  runs:
    a2c: robustness/a2c-split-unscaled
    mpac-all: robustness/mpac-all-split-unscaled
    mpac-all-no-gail: robustness/mpac-all-no-gail-split-unscaled
    mpac-all-no-reference: robustness/mpac-all-no-reference-split-unscaled
    mpac: robustness/mpac-split-unscaled
    mpac-entropy: robustness/mpac-entropy-split-unscaled
    mpac-conserve: robustness/mpac-conserve-split-unscaled
- id: eta1e-3
  label: (b) conserve eta 0.001
  change: 'conserve''s Polyak rate eta = 0.001 (ours: 0.01)'
  why: 'the slow copy follows the policy at rate eta (a smaller eta: a copy further behind, a larger
    KL, a constraint that binds more); at 0.01 lambda_conserve stays near 0, while the paper says
    it "shoots up" and is "used throughout"'
  overrides: [preferences.conserve.eta=0.001]
  alters: [conserve]
  claims: [1, 3, 6]
  runs:
    mpac: robustness/mpac-eta1e-3
    mpac-conserve: robustness/mpac-conserve-eta1e-3
    mpac-all: robustness/mpac-all-eta1e-3
  scope: claim 2 reads Fig. 1a's arms without GAIL and without the reference, which this reading does
    not rerun
- id: eta1e-1
  label: (b) conserve eta 0.1
  change: 'conserve''s Polyak rate eta = 0.1 (ours: 0.01)'
  why: 'the slow copy follows the policy at rate eta (a smaller eta: a copy further behind, a larger
    KL, a constraint that binds more); at 0.01 lambda_conserve stays near 0, while the paper says
    it "shoots up" and is "used throughout"'
  overrides: [preferences.conserve.eta=0.1]
  alters: [conserve]
  claims: [1, 3, 6]
  runs:
    mpac: robustness/mpac-eta1e-1
    mpac-conserve: robustness/mpac-conserve-eta1e-1
    mpac-all: robustness/mpac-all-eta1e-1
  scope: claim 2 reads Fig. 1a's arms without GAIL and without the reference, which this reading does
    not rerun
- id: nobonus
  label: (c) M-PAC without the entropy bonus
  change: 'M-PAC without A2C''s entropy bonus (algo.entropy_coef=0), the entropy preference as its
    "replacement"; A2C keeps its bonus (ours: M-PAC keeps it too). Claim 6''s yardstick, "10% of the
    entropy term A2C adds", stays A2C''s term (0.1 * H of these runs)'
  why: with the bonus, the entropy constraint binds only near a deterministic policy, so its lambda
    stays 0 and M-PAC (entropy) is A2C; without it, the preference has work to do
  overrides: [algo.entropy_coef=0]
  alters: [mpac]
  claims: [1, 3, 6]
  runs:
    mpac: robustness/mpac-nobonus
    mpac-entropy: robustness/mpac-entropy-nobonus
    mpac-conserve: robustness/mpac-conserve-nobonus
    mpac-all: robustness/mpac-all-nobonus
  scope: claim 2 reads Fig. 1a's arms without GAIL and without the reference, which this reading does
    not rerun
- id: gail-positive
  label: (d) GAIL violation positive
  change: 'GAIL''s violation -log pi(a|s) * max(A_GAIL, 0), which cannot go negative (ours: the formula
    as written, -log pi(a|s) * A_GAIL)'
  why: as written, the batch mean is often below the threshold and lambda_GAIL falls back to 0, while
    the paper's "keeps climbing"
  overrides: [preferences.gail.violation=positive]
  alters: [gail]
  claims: [1, 2, 3, 6]
  runs:
    mpac-all: robustness/mpac-all-gail-positive
    mpac-all-no-reference: robustness/mpac-all-no-reference-gail-positive
- id: lambda-lr1e-3
  label: (e) lambda lr x10
  change: 'the multipliers'' learning rate 1e-3, ten times the paper''s (and our default) 1e-4: a
    sensitivity check'
  why: 'at 1e-4 the multipliers move slowly: a constraint can stay violated for many epochs before
    its lambda is large enough to hold it'
  overrides: [algo.lambda_lr=1e-3]
  alters: [mpac]
  claims: [1, 3, 6]
  runs:
    mpac: robustness/mpac-lambda-lr1e-3
    mpac-entropy: robustness/mpac-entropy-lambda-lr1e-3
    mpac-conserve: robustness/mpac-conserve-lambda-lr1e-3
    mpac-all: robustness/mpac-all-lambda-lr1e-3
  scope: claim 2 reads Fig. 1a's arms without GAIL and without the reference, which this reading does
    not rerun
- id: bins5
  label: (f) 5 torque bins
  change: 'Pendulum''s torque in 5 discrete values (ours: 11)'
  why: 'the entropy constraint KL(pi || uniform) <= 2 can bind only where log |A| > 2: log 5 = 1.61,
    never'
  overrides: [env.torque_bins=5]
  alters: [a2c, mpac]
  claims: [3]
  runs:
    a2c: robustness/a2c-bins5
    mpac: robustness/mpac-bins5
    mpac-entropy: robustness/mpac-entropy-bins5
    mpac-conserve: robustness/mpac-conserve-bins5
  kept:
    mpac-all: 'its demonstrations are recorded at 11 torque bins (one expert per env) and a run refuses
      demonstrations of another action count, so M-PAC (all four) keeps 11 bins: Fig. 2''s half of
      "the entropy lambda stays 0" is read at the baseline'
  scope: claims 1, 2 and 6 read M-PAC with demonstrations, which would need an expert and demonstrations
    of this bin count (the workflow makes one per env)
- id: bins21
  label: (f) 21 torque bins
  change: 'Pendulum''s torque in 21 discrete values (ours: 11)'
  why: 'the entropy constraint KL(pi || uniform) <= 2 can bind only where log |A| > 2: log 21 = 3.04,
    more often than at 11'
  overrides: [env.torque_bins=21]
  alters: [a2c, mpac]
  claims: [3]
  runs:
    a2c: robustness/a2c-bins21
    mpac: robustness/mpac-bins21
    mpac-entropy: robustness/mpac-entropy-bins21
    mpac-conserve: robustness/mpac-conserve-bins21
  kept:
    mpac-all: 'its demonstrations are recorded at 11 torque bins (one expert per env) and a run refuses
      demonstrations of another action count, so M-PAC (all four) keeps 11 bins: Fig. 2''s half of
      "the entropy lambda stays 0" is read at the baseline'
  scope: claims 1, 2 and 6 read M-PAC with demonstrations, which would need an expert and demonstrations
    of this bin count (the workflow makes one per env)
- id: acrobot
  label: (g) Acrobot
  change: 'Fig. 1b''s ablation on Acrobot-v1 (3 actions): the appendix lists the classic-control hyper-parameters
    under an Acrobot heading (the runs of sweeps/fig1b_acrobot.yaml)'
  why: the appendix may mean the no-demonstration ablation was run on Acrobot; there the entropy constraint
    cannot bind (log 3 = 1.10 < 2)
  overrides: [env=acrobot]
  alters: [a2c, mpac]
  claims: [3]
  runs:
    a2c: fig1b_acrobot/a2c/acrobot
    mpac: fig1b_acrobot/mpac/acrobot
    mpac-entropy: fig1b_acrobot/mpac-entropy/acrobot
    mpac-conserve: fig1b_acrobot/mpac-conserve/acrobot
  kept:
    mpac-all: 'Fig. 2 is Pendulum''s (no demonstrations on Acrobot): its half of "the entropy lambda
      stays 0" is read at the baseline'
  scope: claims 1, 2 and 6 read M-PAC with demonstrations, which the paper ran on Pendulum
- id: pid
  label: (h) PID multipliers
  change: 'each lambda set by a PID controller on its violation (Stooke, Achiam and Abbeel 2020),
    aimed at 0.9 of the threshold, in place of the paper''s projected SGD at lr 1e-4 (ours: the
    paper''s)'
  why: 'at lr 1e-4 the multipliers barely act: conserve is within its threshold in under half of
    the epochs and its lambda * d stays far below the entropy term, so claims 1, 3 and 6 test a
    mechanism that hardly steers the policy'
  overrides: [algo.multiplier=pid]
  alters: [mpac]
  claims: [1, 2, 3, 6]
  runs:
    mpac-all: robustness/mpac-all-pid
    mpac-all-no-entropy: robustness/mpac-all-no-entropy-pid
    mpac-all-no-conserve: robustness/mpac-all-no-conserve-pid
    mpac-all-no-reference: robustness/mpac-all-no-reference-pid
    mpac-all-no-gail: robustness/mpac-all-no-gail-pid
    mpac: robustness/mpac-pid
    mpac-entropy: robustness/mpac-entropy-pid
    mpac-conserve: robustness/mpac-conserve-pid

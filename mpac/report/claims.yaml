# The paper's claims (loaded by mpac/report/claims.py): each part quotes one statement of the
# paper with where it stands, and names the checks that judge it. A fact is a measure (!Compare,
# !Constraints, ...: the classes of claims.py) by a key; a check (!Faster, !Respected, ...) reads
# facts by their keys. A group is artefact/variant (on Pendulum) or artefact/variant/env.
- number: 1
  title: Constraints are respected
  artefact: fig1a
  tested: each constraint after it settles and at the end of training; lambda's direction
  facts:
    constraints: !Constraints
      groups: [fig1a/mpac-all, fig1b/mpac, fig1b/mpac-entropy, fig1b/mpac-conserve]
    reward: !Compares
      rows:
      - !Compare {x: fig1a/mpac-all, y: fig1a/a2c, score: area_last10}
      - !Compare {x: fig1b/mpac, y: fig1b/a2c, score: area_last10}
      - !Compare {x: fig1b/mpac-entropy, y: fig1b/a2c, score: area_last10}
      - !Compare {x: fig1b/mpac-conserve, y: fig1b/a2c, score: area_last10}
  parts:
  - quote: Experiments in Atari and Pendulum verify that constraints are being respected
    where: Abstract
    test: 'every constraint of Figs. 1a and 1b settles within its threshold + 10% and is met at the
      end in most runs (Atari: claim 4)'
    checks:
    - !Respected {fact: constraints}
  - quote: the lambda_k weight is increased if the preference is violated beyond our threshold. It
      decreases to 0 if the preference metric stays within that threshold.
    where: Section 3 (Multi-Preference Actor Critic)
    test: lambda rises in epochs whose constraint is violated and falls otherwise, in 90% of the epochs
      where it is in play
    checks:
    - !Follows {fact: constraints}
  - quote: ''
    where: ''
    test: 'reward is not given up for the constraints: no M-PAC arm worse than A2C by more than the
      margin (mean of the last 10% of evaluations)'
    ours: true
    checks:
    - !NotWorse {fact: reward}
  figures: [constraints]
  rule_change: constraints are judged after they settle and at the end of training, not by the share
    of all epochs within threshold, which counted the transient while lambda climbs from 0; one constraint
    failing makes the claim partly reproduced
- number: 2
  title: Demonstrations speed learning on Pendulum
  artefact: fig1a
  tested: area under the curve against A2C, paired by seed; the gain early and late
  facts:
    faster: !Compare {x: fig1a/mpac-all, y: fig1a/a2c}
    bc_only: !Compare {x: fig1a/mpac-all-no-gail, y: fig1a/a2c}
    gail_only: !Compare {x: fig1a/mpac-all-no-reference, y: fig1a/a2c}
    no_ref_early: !Compare {x: fig1a/mpac-all, y: fig1a/mpac-all-no-reference, score: area_early}
    no_ref_late: !Compare {x: fig1a/mpac-all, y: fig1a/mpac-all-no-reference, score: area_late}
  parts:
  - quote: with enough data, both GAIL and Behavior Cloning can provide enough guidance for the agent
      to explore and reach the optimal behavior faster than A2C.
    where: Section 5.1 (Pendulum)
    test: M-PAC with both, with BC only and with GAIL only learn faster than A2C
    checks:
    - !Faster
      facts: [faster, bc_only, gail_only]
  - quote: Learning from a reference policy directly is very beneficial initially, while GAIL provides
      a more indirect exploration signal due to its adversarial learning procedure.
    where: Section 5.1 (Pendulum)
    test: removing the reference slows the first third of learning, by more than the last third
    checks:
    - !EarlyGain {early: no_ref_early, late: no_ref_late}
  figures: [fig1a]
  rule_change: the sentence on lambda_GAIL overtaking lambda_reference belongs to Fig. 2's paragraph
    and is judged once, in claim 6
- number: 3
  title: Entropy and conserve speed learning on Pendulum
  artefact: fig1b
  tested: area under the curve against A2C, paired by seed; whether each preference acted
  facts:
    ec: !Compare {x: fig1b/mpac, y: fig1b/a2c}
    e: !Compare {x: fig1b/mpac-entropy, y: fig1b/a2c}
    c: !Compare {x: fig1b/mpac-conserve, y: fig1b/a2c}
    # the two arms that differ only by the entropy preference: identical when it never binds
    twins: !Compare {x: fig1b/mpac, y: fig1b/mpac-conserve}
    weight_ec: !LambdaWeight
      group: fig1b/mpac
      prefs: [entropy, conserve]
    weight_e: !LambdaWeight
      group: fig1b/mpac-entropy
      prefs: [entropy]
    weight_c: !LambdaWeight
      group: fig1b/mpac-conserve
      prefs: [conserve]
    largest_fig1b: !LargestLambda
      groups: [fig1b/mpac, fig1b/mpac-entropy]
      pref: entropy
    bound: !EntropyBound {artefact: fig1b, variant: mpac-entropy}
    acrobot: !Aside
      rows:
      - !Compare {x: fig1b_acrobot/mpac/acrobot, y: fig1b_acrobot/a2c/acrobot}
      - !Compare {x: fig1b_acrobot/mpac-entropy/acrobot, y: fig1b_acrobot/a2c/acrobot}
      - !Compare {x: fig1b_acrobot/mpac-conserve/acrobot, y: fig1b_acrobot/a2c/acrobot}
    acrobot_bound: !EntropyBound {artefact: fig1b_acrobot, variant: mpac-entropy}
  parts:
  - quote: Both these preferences individually and in tandem help the policy learn faster than A2C.
    where: Section 5.1 (Pendulum)
    test: M-PAC with entropy + conserve, entropy only and conserve only learn faster than A2C, where
      the preference acted (lambda * d >= 10% of the entropy term)
    checks:
    - !Faster
      facts: [ec, e, c]
      acted: [weight_ec, weight_e, weight_c]
  - quote: ''
    where: ''
    test: the same ablation on Acrobot, where the appendix's classic-control settings stand under
      an Acrobot heading
    ours: true
    checks:
    - !Faster
      facts: [acrobot]
  figures: [fig1b, weights_fig1b, fig1b_acrobot]
  rule_change: a null with a wide interval, or a preference whose lambda * d never reached 10% of
    the entropy term, is inconclusive, not a failure; the entropy lambda staying 0 is Fig. 2's sentence,
    judged in claim 6
- number: 4
  title: Demonstrations speed learning on Ms. Pac-Man
  artefact: fig3
  tested: area under the curve, with against without demonstrations, paired by seed
  facts:
    speed: !Compare {x: fig3/mpac-all/ms_pacman, y: fig3/mpac/ms_pacman}
    check: !Compare {x: fig3/mpac/ms_pacman, score: final_score}
    expert: !ExpertBeside {env: ms_pacman, artefact: fig3, group: fig3/mpac/ms_pacman}
    constraints: !Constraints
      groups: [fig3/mpac-all/ms_pacman]
      prefs: [reference, gail]
  parts:
  - quote: As expected, M-PAC derives clear benefits from preferences that use demonstrations in the
      form of accelerated policy learning.
    where: Section 5.2 (Using Human Demonstrations)
    test: M-PAC with demonstrations learns faster than M-PAC without
    checks:
    - !Faster
      facts: [speed]
  figures: [fig3]
  gates:  # M-PAC without demonstrations learned at this budget
  - !Faster
    facts: [check]
  caveats:
  - !UnderControl
    fact: constraints
    prefs: [reference, gail]
  rule_change: demonstration constraints that are not yet under control lower the verdict's confidence
    instead of leaving the claim untested
- number: 5
  title: 'Table 1: M-PAC against A2C and PPO on seven games'
  artefact: table1
  tested: final scores on 7 games against our A2C and the paper's PPO
  facts:
    published: !PublishedTally {}
    games: !EachEnv {artefact: table1, x: mpac, y: a2c, x_name: 'M-PAC, {env}', y_name: 'A2C, {env}'}
    a2c_learned: !EachEnv {artefact: table1, x: a2c, x_name: 'A2C, {env}'}
    entropy: !EntropyBound {artefact: table1, variant: mpac}
  parts:
  - quote: Using only conservative updates and entropy regularization, M-PAC outperforms A2C and PPO
      on three games, ties on one, and performs worse on three.
    where: Table 1 caption
    test: per game, M-PAC beats, ties or loses against both our A2C and the paper's PPO
    checks:
    - !AleTally
      fact: games
      artefact: table1
      variant: mpac
      expected: {beats: 3, ties: 1, loses: 3}
  - quote: M-PAC is competitive with PPO and A2C across a variety of games.
    where: Section 5.3 (Without Demonstrations)
    test: no game where M-PAC is worse than our A2C by more than the margin
    checks:
    - !NotWorse {fact: games}
  figures: [fig4]
  gates:
  - !AtScale {artefact: table1}
- number: 6
  title: 'Fig. 2: how the multipliers move'
  artefact: fig2
  tested: lambda and lambda * d of each preference of M-PAC (all four) over training
  facts:
    lambdas: !Constraints
      groups: [fig2/mpac-all]
    weight: !LambdaWeight
      group: fig2/mpac-all
      prefs: [reference, conserve]
    gaps: !LambdaGaps {group: fig2/mpac-all, a: gail, b: reference}
    largest: !LargestLambda
      groups: [fig2/mpac-all]
      pref: entropy
  parts:
  - quote: the lambda associated with behavior cloned reference policy preference (BC) and conservative
      update preference (conserve) shoots up to a value where it can control these values according
      to the threshold we set.
    where: Section 5.1 (Pendulum)
    test: lambda * d reaches 10% of the entropy term and the constraint then settles and is met at
      the end, for BC and for conserve
    checks:
    - !Controls {weight: weight, pref: reference, constraints: lambdas}
    - !Controls {weight: weight, pref: conserve, constraints: lambdas}
  - quote: lambda associated with the GAIL advantages keeps climbing steadily as the advantages keep
      providing signal to the policy, and is eventually weighted more than the behavior cloned reference
      policy.
    where: Section 5.1 (Pendulum)
    test: lambda_GAIL higher over the last 10% than over the first, and above lambda_reference there
    checks:
    - !Climbs {fact: gaps}
    - !EndsAbove {fact: gaps}
  - quote: In all this while, the policy entropy does not stray far enough away from a high entropy
      reference to cause its lambda to increase from 0.
    where: Section 5.1 (Pendulum)
    test: lambda_entropy never leaves 0 in any run
    checks:
    - !StaysZero {fact: largest}
  - quote: Behavior cloning is heavily used near the beginning of learning
    where: Fig. 2 caption
    test: lambda_reference above lambda_GAIL over the first 10%, and BC's term lambda * d peaks in
      the first tenth of training
    checks:
    - !UsedEarly {fact: gaps, weight: weight}
  - quote: Conservative updates are used throughout
    where: Fig. 2 caption
    test: lambda_conserve above 0 in 90% of epochs
    checks:
    - !UsedThroughout {fact: lambdas, pref: conserve, weight: weight}
  figures: [fig2, weights_fig2]
  rule_change: each sentence of Fig. 2 is one part, judged once; BC's early use is read from its weight
    lambda * d, not from lambda (which starts at 0); a multiplier that never acted is inconclusive;
    one part holding makes the claim partly reproduced

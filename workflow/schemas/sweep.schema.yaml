$schema: "https://json-schema.org/draft/2020-12/schema"
description: One artefact of the paper (sweeps/<artefact>.yaml); read by mpac.report.sweeps.
type: object
additionalProperties: false
$defs:
  budget:
    type: object
    additionalProperties: false
    required: [epochs, steps_per_epoch, eval_episodes, eval_max_steps]
    properties:
      epochs: {type: integer, minimum: 1}
      steps_per_epoch: {type: integer, minimum: 1}
      eval_episodes: {type: integer, minimum: 1}
      eval_max_steps: {type: integer, minimum: 1}
  seeds:
    oneOf:
      - {type: integer, minimum: 0}
      - {type: array, items: {type: integer, minimum: 0}, minItems: 1}
      - {type: string, pattern: "^\\s*\\d+(\\s*-\\s*\\d+)?(\\s*,\\s*\\d+(\\s*-\\s*\\d+)?)*\\s*$"}
required: [artefact, title, kind, envs, variants, seeds, budgets]
properties:
  artefact: {type: string, pattern: "^[a-z0-9_]+$"}
  title: {type: string}
  kind: {enum: [table, curves, lambdas]}
  reproduce_at:
    description: >-
      the scale at which the committed reproduction (paper/REPRODUCTION.md) makes this artefact;
      the workflow's default scale, `reproduction`, picks it
    enum: [smoke, small, paper]
    default: small
  envs:
    type: array
    minItems: 1
    items:
      enum: [pendulum, acrobot, cartpole, ms_pacman, beam_rider, breakout, pong, seaquest,
             space_invaders, qbert]
  variants:
    type: array
    minItems: 1
    items:
      type: object
      additionalProperties: false
      required: [id, algo]
      properties:
        id: {type: string, pattern: "^[a-z0-9][a-z0-9-]*$"}
        label: {type: string}
        algo: {enum: [a2c, mpac, sb3_a2c]}
        preferences:
          type: array
          uniqueItems: true
          items: {enum: [entropy, conserve, reference, gail]}
        overrides:
          description: further mpac.train overrides, e.g. preferences.conserve.eta=0.05
          type: array
          items: {type: string, pattern: "^[A-Za-z_][A-Za-z0-9_.]*=.*$"}
  seeds:
    description: the seeds of each scale (or one selection for all)
    oneOf:
      - $ref: "#/$defs/seeds"
      - type: object
        additionalProperties: false
        required: [paper, small, smoke]
        properties:
          paper: {$ref: "#/$defs/seeds"}
          small: {$ref: "#/$defs/seeds"}
          smoke: {$ref: "#/$defs/seeds"}
  budgets:
    type: object
    additionalProperties: false
    required: [paper, small, smoke]
    properties:
      paper: {$ref: "#/$defs/budget"}
      small: {$ref: "#/$defs/budget"}
      smoke: {$ref: "#/$defs/budget"}

$schema: "https://json-schema.org/draft/2020-12/schema"
description: One artefact of the paper (sweeps/<artefact>.yaml); read by mpac.plan.sweeps.
type: object
additionalProperties: false
$defs:
  seeds:
    oneOf:
      - {type: integer, minimum: 0}
      - {type: array, items: {type: integer, minimum: 0}, minItems: 1}
      - {type: string, pattern: "^\\s*\\d+(\\s*-\\s*\\d+)?(\\s*,\\s*\\d+(\\s*-\\s*\\d+)?)*\\s*$"}
required: [artefact, title, kind, envs, variants, seeds]
properties:
  artefact: {type: string, pattern: "^[a-z0-9_]+$"}
  title: {type: string}
  kind:
    description: >-
      what the artefact is: a table (Table 1), curves (evaluation return against steps),
      lambdas (the multipliers against steps), or robustness (the claims re-evaluated under the
      alternative readings of mpac/report/readings.py, a claim x reading table)
    enum: [table, curves, lambdas, robustness]
  reproduce_at:
    description: >-
      the scale at which the committed reproduction (paper/REPRODUCTION.md) makes this artefact;
      the workflow's default scale, `reproduction`, picks it
    enum: [smoke, small, medium, paper]
    default: small
  beside:
    description: >-
      tables (kind table) whose rows are printed below this table's, each at its own
      reproduce_at and labelled with its scale: Table 1 at medium on two games below Table 1 at
      small on seven
    type: array
    items: {type: string, pattern: "^[a-z0-9_]+$"}
  envs:
    type: array
    minItems: 1
    description: env configs (mpac/conf/env/<name>.yaml), checked by mpac.plan.sweeps
    items: {type: string}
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
        algo:
          description: an algo config (mpac/conf/algo/<name>.yaml), checked by mpac.plan.sweeps
          type: string
        preferences:
          type: array
          uniqueItems: true
          description: preferences of mpac.preferences.REGISTRY, checked by mpac.plan.sweeps
          items: {type: string}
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
        required: [paper, medium, small, smoke]
        properties:
          paper: {$ref: "#/$defs/seeds"}
          medium: {$ref: "#/$defs/seeds"}
          small: {$ref: "#/$defs/seeds"}
          smoke: {$ref: "#/$defs/seeds"}

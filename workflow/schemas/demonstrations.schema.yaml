$schema: "https://json-schema.org/draft/2020-12/schema"
description: How each env's expert and demonstrations are made (sweeps/demonstrations.yaml).
type: object
additionalProperties: false
required: [envs]
$defs:
  budget:
    description: the keys of the env's budget (mpac/conf/env/) that the expert changes
    type: object
    additionalProperties: false
    properties:
      epochs: {type: integer, minimum: 1}
      steps_per_epoch: {type: integer, minimum: 1}
      eval_episodes: {type: integer, minimum: 1}
      eval_max_steps: {type: integer, minimum: 1}
  size:
    description: mpac.demos arguments; exactly one of transitions or episodes
    type: object
    additionalProperties: false
    oneOf:
      - required: [transitions]
        not: {required: [episodes]}
      - required: [episodes]
        not: {required: [transitions]}
    properties:
      transitions: {type: integer, minimum: 1}
      episodes: {type: integer, minimum: 1}
      max_steps: {type: integer, minimum: 1}
properties:
  envs:
    type: object
    minProperties: 1
    additionalProperties:
      type: object
      additionalProperties: false
      required: [expert, demos]
      properties:
        expert:
          type: object
          additionalProperties: false
          required: [seed]
          properties:
            seed: {type: integer, minimum: 0}
            overrides: {type: array, items: {type: string, pattern: "^[A-Za-z_][A-Za-z0-9_.]*=.*$"}}
            budgets:
              type: object
              additionalProperties: false
              properties:
                paper: {$ref: "#/$defs/budget"}
                medium: {$ref: "#/$defs/budget"}
                small: {$ref: "#/$defs/budget"}
                smoke: {$ref: "#/$defs/budget"}
        demos:
          type: object
          additionalProperties: false
          required: [seed, size]
          properties:
            seed: {type: integer, minimum: 0}
            size:
              type: object
              additionalProperties: false
              required: [paper, medium, small, smoke]
              properties:
                paper: {$ref: "#/$defs/size"}
                medium: {$ref: "#/$defs/size"}
                small: {$ref: "#/$defs/size"}
                smoke: {$ref: "#/$defs/size"}

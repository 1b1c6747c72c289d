$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  The workflow's config (workflow/config/config.yaml, overridden with --config key=value).
  Validated by the Snakefile with snakemake.utils.validate before any job is planned.
type: object
additionalProperties: false
properties:
  scale:
    description: >-
      which budget of each sweep to run (sweeps/*.yaml); `reproduction` runs each sweep at its
      own reproduce_at, the scales of the committed reproduction (paper/REPRODUCTION.md)
    type: string
    enum: [reproduction, smoke, small, medium, paper]
    default: reproduction
  seeds:
    description: >-
      seeds to run for every artefact: null for each sweep's own (0-9; 0-2 at smoke),
      an int, a list of ints, or ranges like "0-9" or "0,2,5-7" (the robustness study
      runs its own seeds or a subset of them)
    oneOf:
      - type: "null"
      - type: integer
        minimum: 0
      - type: array  # --config seeds=[3,7] gives strings
        items:
          anyOf:
            - {type: integer, minimum: 0}
            - {type: string, pattern: "^\\s*\\d+(\\s*-\\s*\\d+)?\\s*$"}
        minItems: 1
      - type: string
        pattern: "^\\s*\\d+(\\s*-\\s*\\d+)?(\\s*,\\s*\\d+(\\s*-\\s*\\d+)?)*\\s*$"
    default: null
  threads:
    description: threads per training job (passed to mpac.train threads=)
    type: integer
    minimum: 1
    default: 1
  device:
    description: torch device for training jobs (not part of a run's identity)
    type: string
    enum: [auto, cpu, cuda]
    default: auto
  logger:
    description: >-
      experiment tracking for training jobs, passed to mpac.train logger= with csv always first
      (metrics.csv is the source of truth): one name or a list; not part of a run's identity
    oneOf:
      - {type: string, enum: [csv, tensorboard, wandb]}
      - type: array
        items: {type: string, enum: [csv, tensorboard, wandb]}
        minItems: 1
        uniqueItems: true
    default: csv
  results:
    description: the results folder (runs, demonstrations, tables and figures per scale)
    type: string
    default: results
  sweeps:
    description: the folder of sweep files
    type: string
    default: sweeps
required: [scale, threads, device, logger, results, sweeps]

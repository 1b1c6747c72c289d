# Defaults of the workflow's config; override with `--config key=value` (checked against
# workflow/schemas/config.schema.yaml). What runs and at what budget is in sweeps/*.yaml.
scale: reproduction  # each sweep at its reproduce_at (paper/REPRODUCTION.md); or smoke | small | medium | paper
seeds: null     # null: each sweep's seeds (0-9; 0-2 at smoke); else e.g. 0-4, "0,3,7" or [0, 1]
threads: 1      # per training job, passed to mpac.train threads=
device: auto    # auto | cpu | cuda, passed to mpac.train device= (not part of a run's identity)
logger: csv     # csv | tensorboard | wandb, or a list: [csv, tensorboard]; csv is always on
                # (passed to mpac.train logger=, not part of a run's identity)
results: results
sweeps: sweeps

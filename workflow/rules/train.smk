# One training run per cell (env, variant, seed). Memory and the SLURM runtime follow the env's
# kind and budget (common.smk: env_mem_mb, train_runtime).
#
# A job trains into the cell's staging folder and mpac.plan.stage moves the finished run into
# place, with the marker of the numerics version it was made by. The run files are update():
# Snakemake does not delete them before the job, so a rerun that fails (a crash, a kill, a bad
# value) leaves the earlier result as it was; a killed job resumes in its staging folder.
# --overwrite: the staging folder is the workflow's own, so what another config (an edited
# variant's killed job) left there is replaced, not refused; this config's checkpoint resumes.


rule train:
    input:
        demos=train_demos,
    output:
        **{Path(name).stem: update(f"{RUN}/{name}") for name in layout.RUN_FILES},
        numerics=f"{RUN}/{MARKER}",
    params:
        overrides=train_args,
        run_dir=run_dir,
        staging=staging_dir,
    log:
        f"{RESULTS}/{{scale}}/logs/runs/{{env}}/{{variant}}/seed{{seed}}.log",
    benchmark:
        f"{RESULTS}/{{scale}}/logs/runs/{{env}}/{{variant}}/seed{{seed}}.benchmark.tsv"
    threads: config["threads"]
    resources:
        mem_mb=env_mem_mb,
        disk_mb=env_disk_mb,
        runtime=train_runtime,
    conda:
        "../envs/mpac.yaml"
    shell:
        f"python -m mpac.train {{params.overrides}} run_dir={{params.staging}} "
        f"threads={{threads}} device={DEVICE} {LOGGER} progress=log --overwrite > {{log}} 2>&1 && "
        f"python -m mpac.plan.stage {{params.staging}} {{params.run_dir}} {NUMERICS} >> {{log}} 2>&1"

# One training run per cell (env, variant, seed). Memory and the SLURM runtime follow the env's
# kind and budget (common.smk: env_mem_mb, train_runtime).
#
# A job trains into the cell's staging folder and mpac.plan.stage moves the finished run into
# place with the marker of its identity, the rule's one output (common.smk: cell_files asks for
# the marker the run is expected to carry). The run files are not outputs: Snakemake never
# deletes them, so a rerun that fails (a crash, a kill, a bad value) leaves the earlier result
# as it was; a killed job resumes in its staging folder.


rule train:
    input:
        demos=train_demos,
    output:
        marker=f"{RUN}/identity-{{identity}}.json",
    params:
        overrides=train_args,
        run_dir=run_dir,
        staging=staging_dir,
        reads=stage_reads("run"),
    log:
        f"{RESULTS}/{{scale}}/logs/runs/{{env}}/{{variant}}/seed{{seed}}.{{identity}}.log",
    benchmark:
        f"{RESULTS}/{{scale}}/logs/runs/{{env}}/{{variant}}/seed{{seed}}.{{identity}}.benchmark.tsv"
    threads: config["threads"]
    resources:
        mem_mb=env_mem_mb,
        disk_mb=env_disk_mb,
        runtime=train_runtime,
    conda:
        "../envs/mpac.yaml"
    shell:
        f"python -m mpac.train {{params.overrides}} run_dir={{params.staging}} "
        f"threads={{threads}} device={DEVICE} {LOGGER} progress=log > {{log}} 2>&1 && "
        "python -m mpac.plan.stage {params.staging} {params.run_dir} identity-{wildcards.identity}.json "
        "run {params.reads} -- {params.overrides} >> {log} 2>&1"

# One training run per cell (env, variant, seed). Memory and the SLURM runtime follow the env's
# kind and budget (common.smk: env_mem_mb, train_runtime).


rule train:
    input:
        demos=train_demos,
    output:
        **{Path(name).stem: f"{RUN}/{name}" for name in layout.RUN_FILES},
    params:
        overrides=train_args,
        run_dir=run_dir,
    log:
        f"{RESULTS}/{{scale}}/logs/runs/{{env}}/{{variant}}/seed{{seed}}.log",
    benchmark:
        f"{RESULTS}/{{scale}}/logs/runs/{{env}}/{{variant}}/seed{{seed}}.benchmark.tsv"
    threads: config["threads"]
    resources:
        mem_mb=env_mem_mb,
        runtime=train_runtime,
    conda:
        "../envs/mpac.yaml"
    shell:
        f"python -m mpac.train {{params.overrides}} run_dir={{params.run_dir}} "
        f"threads={{threads}} device={DEVICE} {LOGGER} progress=log > {{log}} 2>&1"

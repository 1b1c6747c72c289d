# One training run per cell (env, variant, seed). Classic control and ALE are two rules only so
# that a profile can give them different resources (profiles/slurm/config.yaml).


rule train_classic:
    input:
        demos=train_demos,
    output:
        metrics=f"{RESULTS}/{{scale}}/runs/{{env}}/{{variant}}/seed{{seed}}/metrics.csv",
        summary=f"{RESULTS}/{{scale}}/runs/{{env}}/{{variant}}/seed{{seed}}/summary.json",
        config=f"{RESULTS}/{{scale}}/runs/{{env}}/{{variant}}/seed{{seed}}/config.yaml",
    wildcard_constraints:
        env="|".join(CLASSIC_ENVS),
    params:
        overrides=train_args,
        run_dir=lambda wildcards, output: str(Path(output.summary).parent),
    log:
        f"{RESULTS}/{{scale}}/logs/runs/{{env}}/{{variant}}/seed{{seed}}.log",
    benchmark:
        f"{RESULTS}/{{scale}}/logs/runs/{{env}}/{{variant}}/seed{{seed}}.benchmark.tsv"
    threads: config["threads"]
    resources:
        mem_mb=MEM_MB["classic"],
        runtime=train_runtime,
    conda:
        "../envs/mpac.yaml"
    shell:
        f"python -m mpac.train {{params.overrides}} run_dir={{params.run_dir}} "
        f"threads={{threads}} device={DEVICE} progress=log > {{log}} 2>&1"


rule train_atari:
    input:
        demos=train_demos,
    output:
        metrics=f"{RESULTS}/{{scale}}/runs/{{env}}/{{variant}}/seed{{seed}}/metrics.csv",
        summary=f"{RESULTS}/{{scale}}/runs/{{env}}/{{variant}}/seed{{seed}}/summary.json",
        config=f"{RESULTS}/{{scale}}/runs/{{env}}/{{variant}}/seed{{seed}}/config.yaml",
    wildcard_constraints:
        env="|".join(ATARI_ENVS),
    params:
        overrides=train_args,
        run_dir=lambda wildcards, output: str(Path(output.summary).parent),
    log:
        f"{RESULTS}/{{scale}}/logs/runs/{{env}}/{{variant}}/seed{{seed}}.log",
    benchmark:
        f"{RESULTS}/{{scale}}/logs/runs/{{env}}/{{variant}}/seed{{seed}}.benchmark.tsv"
    threads: config["threads"]
    resources:
        mem_mb=MEM_MB["atari"],
        runtime=train_runtime,
    conda:
        "../envs/mpac.yaml"
    shell:
        f"python -m mpac.train {{params.overrides}} run_dir={{params.run_dir}} "
        f"threads={{threads}} device={DEVICE} progress=log > {{log}} 2>&1"

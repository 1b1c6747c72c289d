# The demonstration chain of sweeps/demonstrations.yaml: an A2C expert, then its demonstrations.
# Neither file is committed (*.pt, results/*/demos/); finished runs do not depend on them
# (common.smk: train_demos), so a fresh clone with a complete cache never remakes them.


rule expert:
    output:
        policy=f"{EXPERT}/policy.pt",
    params:
        overrides=expert_args,
        run_dir=lambda wildcards, output: str(Path(output.policy).parent),
    log:
        f"{RESULTS}/{{scale}}/logs/experts/{{env}}.log",
    threads: config["threads"]
    resources:
        mem_mb=env_mem_mb,
        runtime=expert_runtime,
    conda:
        "../envs/mpac.yaml"
    shell:
        f"python -m mpac.expert {{params.overrides}} run_dir={{params.run_dir}} "
        f"threads={{threads}} device={DEVICE} progress=log > {{log}} 2>&1"


rule demos:
    input:
        policy=f"{EXPERT}/policy.pt",
    output:
        demos=DEMOS,
    params:
        args=demo_args,
    log:
        f"{RESULTS}/{{scale}}/logs/demos/{{env}}.log",
    threads: 1
    resources:
        mem_mb=env_mem_mb,
        runtime=30,
    conda:
        "../envs/mpac.yaml"
    shell:
        "python -m mpac.demos policy={input.policy} {params.args} out={output.demos} > {log} 2>&1"

# The demonstration chain of sweeps/demonstrations.yaml: an A2C expert, then its demonstrations.
# Neither file is committed (*.pt, results/*/demos/); finished runs do not depend on them
# (common.smk: train_demos), so a fresh clone with a complete cache never remakes them.
# The expert trains into a staging folder and carries a numerics marker, as a run does (train.smk,
# --overwrite included).


rule expert:
    output:
        policy=f"{EXPERT}/policy.pt",
        numerics=f"{EXPERT}/{MARKER}",
    params:
        overrides=expert_args,
        run_dir=lambda wildcards, output: str(Path(output.policy).parent),
        staging=lambda wildcards, output: layout.staging_dir(Path(output.policy).parent),
    log:
        f"{RESULTS}/{{scale}}/logs/experts/{{env}}.log",
    threads: config["threads"]
    resources:
        mem_mb=env_mem_mb,
        disk_mb=env_disk_mb,
        runtime=expert_runtime,
    conda:
        "../envs/mpac.yaml"
    shell:
        f"python -m mpac.expert {{params.overrides}} run_dir={{params.staging}} "
        f"threads={{threads}} device={DEVICE} progress=log --overwrite > {{log}} 2>&1 && "
        f"python -m mpac.plan.stage {{params.staging}} {{params.run_dir}} {NUMERICS} >> {{log}} 2>&1"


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
        disk_mb=env_disk_mb,
        runtime=30,
    conda:
        "../envs/mpac.yaml"
    shell:
        "python -m mpac.demos policy={input.policy} {params.args} out={output.demos} > {log} 2>&1"

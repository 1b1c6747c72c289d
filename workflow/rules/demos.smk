# The demonstration chain of sweeps/demonstrations.yaml: an A2C expert, then its demonstrations.
# Each carries the marker of its identity, as a run does (train.smk); the demonstrations' identity
# holds their expert's. Neither policy.pt nor the demonstration file is committed; finished runs
# do not depend on them (common.smk: train_demos), so a fresh clone with a complete cache never
# remakes them.


rule expert:
    output:
        marker=f"{EXPERT}/identity-{{identity}}.json",
    params:
        overrides=expert_args,
        run_dir=lambda wildcards, output: str(Path(output.marker).parent),
        staging=lambda wildcards, output: layout.staging_dir(Path(output.marker).parent),
    log:
        f"{RESULTS}/{{scale}}/logs/experts/{{env}}.{{identity}}.log",
    threads: config["threads"]
    resources:
        mem_mb=env_mem_mb,
        disk_mb=env_disk_mb,
        runtime=expert_runtime,
    conda:
        "../envs/mpac.yaml"
    shell:
        f"python -m mpac.expert {{params.overrides}} run_dir={{params.staging}} "
        f"threads={{threads}} device={DEVICE} progress=log > {{log}} 2>&1 && "
        "python -m mpac.plan.stage {params.staging} {params.run_dir} identity-{wildcards.identity}.json "
        "expert -- {params.overrides} >> {log} 2>&1"


rule demos:
    input:
        expert=lambda wildcards: expert_marker(wildcards.scale, wildcards.env),
    output:
        marker=f"{Path(DEMOS).parent}/identity-{{identity}}.json",
    params:
        args=demo_args,
        recorded=demo_identity_args,
        reads=stage_reads("demos"),
        policy=lambda wildcards, input: str(Path(input.expert).parent / "policy.pt"),
        folder=lambda wildcards, output: str(Path(output.marker).parent),
        out=lambda wildcards, output: str(Path(output.marker).parent / Path(DEMOS).name),
    log:
        f"{RESULTS}/{{scale}}/logs/demos/{{env}}.{{identity}}.log",
    threads: 1
    resources:
        mem_mb=env_mem_mb,
        disk_mb=env_disk_mb,
        runtime=30,
    conda:
        "../envs/mpac.yaml"
    shell:
        "python -m mpac.demos policy={params.policy} {params.args} out={params.out} > {log} 2>&1 && "
        "python -m mpac.plan.stage --mark {params.folder} identity-{wildcards.identity}.json demos "
        "{params.reads} -- {params.recorded} >> {log} 2>&1"

# Tables and figures from finished runs (python -m mpac.report); cheap, so always local.


rule table1:
    input:
        runs=cell_files("table1"),
        sweep=f"{config['sweeps']}/table1.yaml",
        published="paper/published_table1.csv",
    output:
        table_files("table1"),
    params:
        **report_params("table1"),
        results=lambda wildcards, output: str(Path(output[0]).parents[2]),
        sweeps=lambda wildcards, input: str(Path(input.sweep).parent),
        prefix=lambda wildcards, output: str(Path(output[0]).with_suffix("")),
    log:
        f"{RESULTS}/{artefact_scale('table1')}/logs/tables/table1.log",
    localrule: True
    conda:
        "../envs/mpac.yaml"
    shell:
        "python -m mpac.report table1 --scale {params.scale} --seeds {params.seeds} "
        "--results {params.results} --sweeps {params.sweeps} --published {input.published} "
        "--out {params.prefix} > {log} 2>&1"


for _figure in FIGURES:

    rule:
        name:
            f"make_{_figure}"
        input:
            runs=cell_files(_figure),
            sweep=f"{config['sweeps']}/{_figure}.yaml",
        output:
            figure_files(_figure),
        params:
            **report_params(_figure),
            artefact=_figure,
            results=lambda wildcards, output: str(Path(output[0]).parents[2]),
            sweeps=lambda wildcards, input: str(Path(input.sweep).parent),
            prefix=lambda wildcards, output: str(Path(output[0]).with_suffix("")),
        log:
            f"{RESULTS}/{artefact_scale(_figure)}/logs/figures/{_figure}.log",
        localrule: True
        conda:
            "../envs/mpac.yaml"
        shell:
            "python -m mpac.report {params.artefact} --scale {params.scale} "
            "--seeds {params.seeds} --results {params.results} --sweeps {params.sweeps} "
            "--out {params.prefix} > {log} 2>&1"

    rule:
        name:
            _figure
        input:
            figure_files(_figure),
        localrule: True


rule figures:
    input:
        [figure_files(f) for f in FIGURES],
    localrule: True


# The reproduction report: every sweep at its reproduce_at scale, whatever --config scale says.
# It has no output files on purpose, so that `snakemake report` always rebuilds it (from the
# cached runs: seconds) and the committed paper/REPRODUCTION.md never looks up to date by mistake.
rule report:
    input:
        runs=[f for a in PLAN.sweeps for f in cell_files(a, REPRODUCTION)],
        sweeps=[str(sweep.path) for sweep in PLAN.sweeps.values()],
        published="paper/published_table1.csv",
    params:
        # results/<scale>/runs/<env>/<variant>/seed<s>/<file> -> results
        results=lambda wildcards, input: str(Path(input.runs[0]).parents[5]),
        sweeps=lambda wildcards, input: str(Path(input.sweeps[0]).parent),
        out=REPORT,
    log:
        f"{RESULTS}/logs/report.log",
    localrule: True
    conda:
        "../envs/mpac.yaml"
    shell:
        "python -m mpac.report reproduction --out {params.out} --results {params.results} "
        "--sweeps {params.sweeps} --published {input.published} > {log} 2>&1"

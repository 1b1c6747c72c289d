# Tables and figures from finished runs (python -m mpac.report); cheap, so always local.
# One rule per artefact of sweeps/, named after it: `snakemake table1`, `snakemake fig1a`, ...,
# `snakemake robustness` (the claim x reading table of sweeps/robustness.yaml).
# Their PNGs and Table 1's .md/.csv are marked for Snakemake's HTML report (`snakemake --report
# report.html`), captioned from workflow/report/ (report_files.smk: in_report).


for _artefact in PLAN.sweeps:

    rule:
        name:
            _artefact
        input:
            runs=cell_files(_artefact),
            sweep=str(PLAN.sweeps[_artefact].path),
            # a table sits beside the published numbers; a figure and the robustness study read
            # none
            published=["paper/published_table1.csv"] if _artefact in TABLES else [],
            warned=warn_when_planned(_artefact),
        output:
            in_report(_artefact, artefact_files(_artefact)),
            stamp=touch(made_stamp(_artefact)),
        # what it makes, not the hundreds of run files it reads (Snakemake's default listing)
        message:
            made_message(_artefact)
        params:
            **report_params(_artefact),
            artefact=_artefact,
            results=results_dir,
            sweeps=sweeps_dir,
            prefix=lambda wildcards, output: str(Path(output[0]).with_suffix("")),
            published=lambda wildcards, input: (
                f"--published {input.published[0]}" if input.published else ""
            ),
            beside="--beside" if beside_files(_artefact) else "",
        log:
            f"{RESULTS}/{artefact_scale(_artefact)}/logs/{'figures' if _artefact in FIGURES else 'tables'}/{_artefact}.log",
        localrule: True
        conda:
            "../envs/mpac.yaml"
        shell:
            "python -m mpac.report {params.artefact} --scale {params.scale} "
            "--seeds {params.seeds} --results {params.results} --sweeps {params.sweeps} "
            "{params.published} {params.beside} --out {params.prefix} > {log} 2>&1"


# Table 1's runs aggregated over its seven games as rliable draws them (mpac/report/aggregate.py):
# no runs of its own, so it is made wherever Table 1 can be.
if ALE_AGGREGATE_OF in PLAN.sweeps:  # not while Table 1's sweep is set aside as broken

    rule ale_aggregate:
        input:
            runs=cell_files(ALE_AGGREGATE_OF),
            sweep=str(PLAN.sweeps[ALE_AGGREGATE_OF].path),
            random_human="paper/atari_random_human.csv",
            warned=warn_when_planned(ALE_AGGREGATE_OF),
        output:
            in_report(ALE_AGGREGATE, ale_aggregate_files()),
            stamp=touch(made_stamp(ALE_AGGREGATE_OF, ALE_AGGREGATE)),
        message:
            made_message(ALE_AGGREGATE_OF, ALE_AGGREGATE)
        params:
            **report_params(ALE_AGGREGATE_OF),
            results=results_dir,
            sweeps=lambda wildcards, input: str(Path(input.sweep).parent),
            prefix=lambda wildcards, output: str(Path(output[0]).with_suffix("")),
        log:
            f"{RESULTS}/{artefact_scale(ALE_AGGREGATE_OF)}/logs/figures/{ALE_AGGREGATE}.log",
        localrule: True
        conda:
            "../envs/mpac.yaml"
        shell:
            f"python -m mpac.report {ALE_AGGREGATE} --scale {{params.scale}} "
            "--seeds {params.seeds} --results {params.results} --sweeps {params.sweeps} "
            "--out {params.prefix} > {log} 2>&1"


rule figures:
    input:
        [artefact_targets(f) for f in FIGURES],
        ale_aggregate_targets(),
    message:
        f"figures: every figure, under {RESULTS}/"
    localrule: True


# The reproduction report: every paper sweep (not sweeps/user/) at its reproduce_at scale,
# whatever --config scale says. It only aggregates: it never plans training (common.smk).
# It is remade when what it is made from changes: the params hold a digest of its runs, sweeps,
# published table and the report's code (mpac/report/), since the profiles' rerun triggers look
# at params, not at mtimes. `snakemake --cores 2 --forcerun=report report` remakes it anyway (seconds, from the
# cached runs). Its figures are in Snakemake's HTML report, each with the caption the report
# gives it (reproduction/captions.rst, which the report writes).
rule report:
    input:
        runs=report_runs,  # none: it names missing runs and stops (common.smk)
        broken=refuse_if_broken(PAPER),
        sweeps=[str(PLAN.sweeps[a].path) for a in PAPER if a in PLAN.sweeps],
        published="paper/published_table1.csv",
        before=REPORT_BEFORE,  # the verdicts under the previous rules, and before the rerun
        bench=REPORT_BENCH,  # fp32 against bf16
    output:
        report=REPORT,
        figures=report(
            directory(REPORT_FIGURES),
            patterns=["{name}.png"],
            caption=f"../../{REPORT_FIGURES}/captions.rst",
            category="Reproduction report",
        ),
    params:
        results=results_dir,
        sweeps=lambda wildcards, input: str(Path(input.sweeps[0]).parent),
        made_from=report_digest,
    log:
        f"{RESULTS}/logs/report.log",
    localrule: True
    conda:
        "../envs/mpac.yaml"
    shell:
        "python -m mpac.report reproduction --out {output.report} --results {params.results} "
        "--sweeps {params.sweeps} --published {input.published} > {log} 2>&1"

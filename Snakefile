# The paper's artefacts, end to end: `snakemake --cores 2 table1` (or fig1a, fig1b, fig2, fig3,
# fig4, peer_pendulum, peer_atari, figures, all), and `snakemake --cores 2 report`, which writes
# paper/REPRODUCTION.md from the runs. `--config scale=smoke|small|paper seeds=0-4`.
# See docs/WORKFLOW.md.
#
# Runs live in results/<scale>/runs/<env>/<variant>/seed<s>/ and are committed (metrics.csv,
# summary.json, config.yaml): with the default profile's rerun triggers, a complete cache plans no
# training job, on a fresh clone too.
import sys

from snakemake.utils import min_version, validate

min_version("8.0")
# The workflow's own checkout provides mpac (as `python -m mpac...` in its jobs does), not
# whichever checkout happens to be installed.
sys.path.insert(0, workflow.basedir)


configfile: "workflow/config/config.yaml"


validate(config, "workflow/schemas/config.schema.yaml")


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/report_files.smk"
include: "workflow/rules/train.smk"
include: "workflow/rules/demos.smk"
include: "workflow/rules/aggregate.smk"


rule all:
    default_target: True
    input:
        table_files(),
        [figure_files(f) for f in FIGURES],
        ale_aggregate_files(),

# The paper's artefacts, end to end: `snakemake --cores 2 table1` (or fig1a, fig1b, fig2, fig3,
# fig4, fig1b_acrobot, peer_pendulum, peer_atari, robustness, gail_weight, gail_capped, figures,
# all), and `snakemake --cores 2 report`, which writes paper/REPRODUCTION.md from the runs.
# `--config scale=smoke|small|medium|paper seeds=0-4`.
# See docs/WORKFLOW.md.
#
# Runs live in results/<scale>/runs/<env>/<variant>/seed<s>/ and are committed (metrics.csv,
# summary.json, config.yaml, and the identity-<id>.json marker of what decides their numbers): with
# the default profile's rerun triggers, a complete cache of current identities plans no
# training job, on a fresh clone too. User sweeps: sweeps/user/, target `user`.
import sys

import yaml
from snakemake.utils import min_version, validate

min_version("8.0")
# The workflow's own checkout provides mpac (as `python -m mpac...` in its jobs does), not
# whichever checkout happens to be installed.
sys.path.insert(0, workflow.basedir)


configfile: "workflow/config/config.yaml"


# A bad --config is one line and exit status 2 (with "did you mean" for an unknown key); the
# schema's validate stays as the full check.
from mpac.plan.check import check_config, check_targets, invocation

_problem = check_config(config, yaml.safe_load(open("workflow/schemas/config.schema.yaml")))
if _problem:
    print(_problem, file=sys.stderr)
    sys.exit(2)
validate(config, "workflow/schemas/config.schema.yaml")


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/report_files.smk"
include: "workflow/rules/train.smk"
include: "workflow/rules/demos.smk"
include: "workflow/rules/aggregate.smk"


# The paper's artefacts (sweeps/*.yaml); a user's own sweeps (sweeps/user/) are `user`.
rule all:
    default_target: True
    input:
        refuse_if_broken(PAPER),
        [artefact_targets(a) for a in PAPER if a in PLAN.sweeps],
        ale_aggregate_targets(),
    message:
        f"all: the tables and figures of the paper's sweeps, under {RESULTS}/"


rule user:
    input:
        refuse_if_broken(USER),
        [artefact_targets(a) for a in USER if a in PLAN.sweeps],
    message:
        f"user: the tables and figures of the sweeps in {config['sweeps']}/user/, under {RESULTS}/"
    localrule: True


# A sweep set aside as broken (common.smk) keeps its name as a target: asked for, it refuses with
# its one line; every other target plans as usual.
for _name in PLAN.broken:
    if _name not in PLAN.sweeps and "/" not in _name:

        rule:
            name:
                _name
            input:
                refuse_if_broken([_name]),
            localrule: True


# The command line, now that every rule is known (None through Snakemake's API): a misspelt
# target, or one --forcerun swallowed, is one line and exit status 2 (with "did you mean"); a
# sweep set aside is named in one line, by its targets' refusal where one is asked for
# (refuse_if_broken), else here, while every other target plans; linting says every sweep's
# standing warnings, which a plan says only of the sweeps it plans (common.smk: WARNINGS).
ASKED = invocation(sys.argv)
if ASKED is not None and not ASKED.job:
    _problem = check_targets(ASKED, {r.name: not r.has_wildcards() for r in workflow.rules})
    if _problem:
        print(_problem, file=sys.stderr)
        sys.exit(2)
for _name, _line in PLAN.broken.items():
    _refusing = {_name, "all", "report"} if _name in PAPER else {_name, "user"}
    if ASKED is None or not (ASKED.job or ASKED.asks_for(_refusing)):
        print(f"warning: {_line}; set aside: its targets refuse", file=sys.stderr)
if ASKED is not None and ASKED.lint:
    for _line in sorted(line for lines in WARNINGS.values() for line in lines):
        print(f"warning: {_line}", file=sys.stderr)

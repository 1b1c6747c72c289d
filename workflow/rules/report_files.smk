# What Snakemake's HTML report shows (`snakemake --report report.html`): which outputs of the
# artefact rules (aggregate.smk) are marked with report(), their captions (workflow/report/) and
# categories; and the files of the ALE aggregate, which is not a sweep of its own.
from pathlib import Path

from mpac.report.aggregate import ARTEFACT as ALE_AGGREGATE, SWEEP as ALE_AGGREGATE_OF

CAPTIONS = Path(workflow.basedir, "workflow", "report")  # one <artefact>.rst per artefact
# In the HTML report: a figure's PNG (its PDF is the same picture); a table's .html, shown as it
# is, and its .md and .csv, to download
IN_REPORT = (".png", ".html", ".md", ".csv")


def report_category(artefact):
    if artefact in TABLES or artefact == ALE_AGGREGATE:
        return "Table 1"
    if artefact in STUDIES:
        return "Robustness"
    return "Peer checks" if artefact.startswith("peer_") else "Figures"


def in_report(artefact, files):
    """The files, those the HTML report shows marked with report() and the artefact's caption
    (workflow/report/<artefact>.rst, or the generic artefact.rst for a sweep that has none)."""
    caption = CAPTIONS / f"{artefact}.rst"
    caption = str(caption if caption.exists() else CAPTIONS / "artefact.rst")
    scale = artefact_scale(ALE_AGGREGATE_OF if artefact == ALE_AGGREGATE else artefact)
    return [report(f, caption=caption, category=report_category(artefact),
                   subcategory=f"scale {scale}") if f.endswith(IN_REPORT) else f
            for f in files]  # fmt: skip


def ale_aggregate_files():
    if ALE_AGGREGATE_OF not in PLAN.sweeps:  # Table 1's sweep set aside as broken (common.smk)
        return []
    scale = artefact_scale(ALE_AGGREGATE_OF)
    prefix = f"{RESULTS}/{scale}/figures/{ALE_AGGREGATE}"
    return [f"{prefix}{part}.{ext}" for part in ("", "-profile") for ext in ("pdf", "png")]



def ale_aggregate_targets():
    """Its files and its stamp (common.smk: made_stamp)."""
    if ALE_AGGREGATE_OF not in PLAN.sweeps:
        return []
    return [*ale_aggregate_files(), made_stamp(ALE_AGGREGATE_OF, ALE_AGGREGATE)]

"""The paper's sentences with where each stands, from its LaTeX source: ``paper/sentences.json``.

``python paper/paper_sentences.py PAPER.tex > paper/sentences.json``. The reproduction report
quotes the paper's statements; a test checks each quote against this file, so the quotes are the
paper's own words, not a paraphrase. Inline math is written as text (``$\\lambda$`` as lambda),
references as the numbers LaTeX gives them (Fig. 1a, Table 1, Section 5.1).
"""

from __future__ import annotations

import json
import re
import sys

MATH = {r"\lambda_k": "lambda_k", r"\lambda": "lambda", "0": "0", "-195": "-195"}
ABBREVIATIONS = ("e.g.", "i.e.", "et al.", "Ms.", "vs.", "Fig.")


def math_text(m: re.Match) -> str:
    inner = m.group(1).strip()
    return MATH.get(inner, inner)


def clean(text: str, labels: dict[str, str]) -> str:
    text = re.sub(r"(?<!\\)%.*", "", text)  # LaTeX comments
    text = re.sub(r"\\ref\{([^}]*)\}", lambda m: labels.get(m.group(1), "?"), text)
    text = re.sub(r"~?\\cite[pt]?\{[^}]*\}", "", text)
    text = re.sub(r"\$([^$]*)\$", math_text, text)
    text = re.sub(r"\\small\b", "", text)
    text = re.sub(r"\\(?:textbf|emph)\{([^}]*)\}", r"\1", text)
    text = text.replace("{", "").replace("}", "").replace("~", " ").replace("\\", "")
    return re.sub(r"\s+", " ", text).strip()


def sentences(text: str) -> list[str]:
    protected = text
    for i, abbr in enumerate(ABBREVIATIONS):
        protected = protected.replace(abbr, f"@{i}@")
    parts = re.split(r"(?<=[.?!])\s+(?=[A-Z(]|lambda )", protected)
    for i, abbr in enumerate(ABBREVIATIONS):
        parts = [p.replace(f"@{i}@", abbr) for p in parts]
    return [p.strip() for p in parts if len(p.strip()) > 3]


def labels_of(tex: str) -> dict[str, str]:
    """What LaTeX prints for each label: sections, figures (with subfigures), the table."""
    labels, counts = {}, {"section": 0, "subsection": 0, "figure": 0, "table": 0, "sub": 0}
    appendix = False
    for m in re.finditer(
        r"\\(appendix|section|subsection|begin\{figure\}|begin\{table\}|begin\{subfigure\}"
        r"|end\{subfigure\}|label)\{?([^}\n]*)",
        tex,
    ):
        kind, arg = m.group(1), m.group(2)
        if kind == "appendix":
            appendix, counts["section"] = True, 0
        elif kind in ("section", "subsection"):
            counts[kind] += 1
            counts["subsection"] = 0 if kind == "section" else counts["subsection"]
            number = chr(64 + counts["section"]) if appendix else str(counts["section"])
            current = number if kind == "section" else f"{number}.{counts['subsection']}"
        elif kind == "begin{figure}":
            counts["figure"], counts["sub"] = counts["figure"] + 1, 0
            current = str(counts["figure"])
        elif kind == "begin{table}":
            counts["table"] += 1
            current = str(counts["table"])
        elif kind == "end{subfigure}":
            current = str(counts["figure"])
        elif kind == "begin{subfigure}":
            counts["sub"] += 1
            current = f"{counts['figure']}{chr(96 + counts['sub'])}"
        else:
            labels[arg] = current
    return labels


def braced(text: str, start: int) -> str:
    """The text inside the braces that open at ``text[start]``."""
    depth = 0
    for i in range(start, len(text)):
        depth += {"{": 1, "}": -1}.get(text[i], 0)
        if depth == 0:
            return text[start + 1 : i]
    return text[start + 1 :]


def captions(body: str, labels: dict[str, str]) -> list[dict[str, str]]:
    """The caption of each figure and table (not its subfigures'), as ``Fig. 2 caption``."""
    out = []
    for env in re.finditer(r"\\begin\{(figure|table)\}(.*?)\\end\{\1\}", body, re.S):
        kind, inner = ("Fig." if env.group(1) == "figure" else "Table"), env.group(2)
        inner = re.sub(r"\\begin\{subfigure\}.*?\\end\{subfigure\}", " ", inner, flags=re.S)
        label = re.search(r"\\label\{([^}]*)\}", inner)
        at = inner.find("\\caption{")
        if at < 0:
            continue
        text = braced(inner, at + len("\\caption"))
        name = labels.get(label.group(1), "?") if label else "?"
        out += [{"where": f"{kind} {name} caption", "sentence": s}
                for s in sentences(clean(text, labels))]  # fmt: skip
    return out


def main(path: str) -> list[dict[str, str]]:
    tex = open(path).read()
    labels = labels_of(tex)
    body = tex[tex.index(r"\begin{abstract}") : tex.index(r"\bibliographystyle")]
    out = captions(body, labels)
    body = re.sub(r"\\begin\{(figure|table|align)\}.*?\\end\{\1\}", " ", body, flags=re.S)
    where, number = "Abstract", {"section": 0, "subsection": 0}
    for token in re.split(r"(\\(?:sub)*section\*?\{[^}]*\})", body):
        head = re.match(r"\\((?:sub)*section)\*?\{([^}]*)\}", token)
        if head:
            kind, title = head.groups()
            if kind in number:
                number[kind] += 1
                number["subsection"] = 0 if kind == "section" else number["subsection"]
            n, sub = number["section"], number["subsection"]
            where = f"Section {n}.{sub}" if kind == "subsection" else f"Section {n}"
            where += f" ({title})"
            continue
        token = re.sub(r"\\(begin|end)\{[^}]*\}(\[[^]]*\])?|\\item|\\label\{[^}]*\}", " ", token)
        out += [{"where": where, "sentence": s} for s in sentences(clean(token, labels))]
    return out


if __name__ == "__main__":
    json.dump(main(sys.argv[1]), sys.stdout, indent=1, ensure_ascii=False)
    sys.stdout.write("\n")

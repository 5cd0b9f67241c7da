"""``waiter report DIR``: one self-contained HTML page of a campaign, to open in a browser.

The page holds the campaign's outcome counts and run table, its statistics (the analysis of
:mod:`.analysis`: cells, ANOVA, normality, effects, pairwise tests), every figure of :mod:`.plots`
(embedded as PNG data, so the file travels alone), the campaign definition and the versions and
machine the runs recorded. It refers to nothing outside itself: no script, no style sheet, no
network.
"""

from __future__ import annotations

import base64
import html
import json
import re
from pathlib import Path

import pandas as pd

from .analysis import analyze, load_runs
from .plots import plot_campaign

STYLE = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 2em auto; max-width: 1150px; color: #222; }
h1 { font-size: 1.6em; } h2 { font-size: 1.3em; border-bottom: 1px solid #ccc; margin-top: 1.6em; } h3 { font-size: 1.1em; }
table { border-collapse: collapse; font-size: 0.8em; margin: 0.6em 0; display: block; overflow-x: auto; }
th, td { border: 1px solid #ccc; padding: 2px 6px; text-align: right; white-space: nowrap; }
th { background: #f0f0f0; } td:first-child, th:first-child { text-align: left; }
img { max-width: 100%; border: 1px solid #eee; margin: 0.5em 0; }
pre { background: #f7f7f7; padding: 0.6em; overflow-x: auto; font-size: 0.8em; }
code { background: #f3f3f3; padding: 0 3px; } .note { color: #555; font-size: 0.9em; }
"""
RUN_COLUMNS = ("run_index", "run_id", "variant", "status", "slip_max_m", "R", "T", "S", "qp_failures", "fallback_solves",
               "tick_us.median", "tick_us.p99", "realtime_factor")
"""The run table's columns (the swept columns come first)."""


def _inline(text: str) -> str:
    """Markdown's inline code and bold in escaped text."""
    text = html.escape(text)
    text = re.sub(r"`([^`]+)`", r"<code>\1</code>", text)
    return re.sub(r"\*\*([^*]+)\*\*", r"<b>\1</b>", text)


def markdown_to_html(md: str) -> str:
    """The Markdown the analysis writes (headings, paragraphs, lists, pipe tables) as HTML."""
    out, table, para = [], [], []

    def flush():
        if para:
            out.append(f"<p>{_inline(' '.join(para))}</p>")
            para.clear()
        if table:
            rows = [r for r in table if not re.fullmatch(r"\|(\s*-+\s*\|)+", r.replace(":", "-"))]
            cells = [[c.strip() for c in r.strip().strip("|").split("|")] for r in rows]
            head = "".join(f"<th>{_inline(c)}</th>" for c in cells[0])
            body = "".join("<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in r) + "</tr>" for r in cells[1:])
            out.append(f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>")
            table.clear()

    for line in md.splitlines():
        if line.startswith("|"):
            if para:
                flush()
            table.append(line)
            continue
        if table:
            flush()
        m = re.match(r"(#{1,6})\s+(.*)", line)
        if m:
            flush()
            level = min(len(m.group(1)) + 1, 6)  # the page's own title is the h1
            out.append(f"<h{level}>{_inline(m.group(2))}</h{level}>")
        elif line.startswith("- "):
            flush()
            out.append(f"<ul><li>{_inline(line[2:])}</li></ul>")
        elif line.strip():
            para.append(line.strip())
        else:
            flush()
    flush()
    return "\n".join(out).replace("</ul>\n<ul>", "\n")


def _figure(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode()
    return f'<figure><img alt="{html.escape(path.stem)}" src="data:image/png;base64,{data}"><figcaption class="note">{html.escape(path.name)}</figcaption></figure>'


def _versions(df: pd.DataFrame) -> pd.DataFrame:
    cols = [c for c in df.columns if c.startswith(("version.", "env."))]
    rows = [{"package or machine": c.split(".", 1)[1] if c.startswith("version.") else c,
             "values in the runs": ", ".join(sorted({str(v) for v in df[c].dropna()}))} for c in cols]
    return pd.DataFrame(rows)


def build_report(directory: str | Path) -> str:
    """The report's HTML (the figures and the analysis are made first, into DIR/plots and DIR/analysis)."""
    d = Path(directory)
    df, info = load_runs(d)
    analysis_md = analyze(d)
    paths, why = plot_campaign(d)
    figures = sorted(p for p in paths if p.suffix == ".png")
    name = info.get("name", d.name)
    counts = df["status"].value_counts() if "status" in df else pd.Series(dtype=int)
    swept = [c for c in df.columns if c.startswith(("object.", "controller.", "planner.", "robot.", "scenario.", "sim.", "perturb."))]
    runs = df[[c for c in (*swept, *RUN_COLUMNS) if c in df.columns]]
    parts = [
        f"<h1>Campaign <code>{html.escape(name)}</code></h1>",
        f"<p>{html.escape(info.get('description', ''))}</p>",
        f"<p>{len(df)} runs; outcomes: " + ", ".join(f"{html.escape(str(k))} {v}" for k, v in counts.items()) + "</p>",
        "<h2>Figures</h2>",
        *(_figure(p) for p in figures),
        *(f'<p class="note">{html.escape(w)}</p>' for w in why),
        "<h2>Statistics</h2>",
        markdown_to_html(analysis_md),
        "<h2>Runs</h2>",
        runs.to_html(index=False, na_rep="", float_format=lambda v: f"{v:.4g}", border=0),
        "<h2>Campaign definition</h2>",
        f"<pre>{html.escape(json.dumps(info, indent=1, default=str))}</pre>",
        "<h2>Versions and machine</h2>",
        _versions(df).to_html(index=False, border=0),
    ]
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>Campaign {html.escape(name)}</title><style>{STYLE}</style></head><body>\n" + "\n".join(parts) + "\n</body></html>\n")


def write_report(directory: str | Path, out: str | Path | None = None) -> Path:
    """Write the report to ``out`` (default ``DIR/report.html``), atomically; its path."""
    from ..outputs import write_text_atomic

    target = Path(out) if out else Path(directory) / "report.html"
    write_text_atomic(target, build_report(directory))
    return target

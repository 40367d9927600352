"""The reader's report (rule ``html_report``): one static page, ``results/index.html``, with the
claims table first (each verdict, linked to the figures and tables behind it), then one section per
claim or experiment: its figures inline with their captions (``report/*.rst``, the captions of
Snakemake's report) and the claims they support, and its tables as tables.

Figures are linked relative to the page (``../paper_figures/...``), tables are rendered from the
run's Markdown (markdown-it-py, each pipe table checked cell by cell: :func:`markdown_html`) or CSV
(pandas ``to_html``). The page has no script: ``tests/test_report_page.py`` opens it in headless
Chromium and measures it.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from types import SimpleNamespace

import pandas as pd
from docutils.core import publish_parts
from jinja2 import Environment, StrictUndefined
from markdown_it import MarkdownIt
from markupsafe import Markup

from msk.io import atomic_path
from msk.repro.manifest import STALE
from msk.repro.workflow import VERDICTS, start_log

# (anchor, title, claims, figures as (file pattern in the figures folder, caption in report/, fixed
# wildcards), tables in the results folder); a pattern's {name} fields are the rule's wildcards,
# handed to its caption as snakemake.wildcards.name
SECTIONS = [
    ("support", "Local and gradual support, certified kernels (Figures 1, 4)", ["C1", "C2", "C4", "C15"],
     [("figure1.png", "figure1.rst", {}), ("figure4_{mesh}.png", "figure4.rst", {})],
     ["support_growth.csv", "figure1_supports.csv"]),
    ("limits", "Limits at and beyond t_max", ["C3", "C4"], [], ["limits.md"]),
    ("solvers", "Solvers agree; P_t is not negative", ["C7", "C9"], [], ["solver_agreement.md"]),
    ("stretching", "1D stretching (Figure 2)", ["C10"], [("figure2.png", "figure2.rst", {})],
     ["figure2_1d.md"]),
    ("figure5", "Original and variant side by side (Figure 5)", ["C5", "C6", "C8"],
     [("figure5.png", "figure5.rst", {})], []),
    ("partial", "Partial models", ["C5"],
     [("robustness_{experiment}.png", "robustness.rst", {"experiment": "partial"})],
     ["robustness_partial.md"]),
    ("isometries", "Isometries and near-isometric deformations", ["C6"],
     [("robustness_{experiment}.png", "robustness.rst", {"experiment": "deformation"})],
     ["robustness_deformation.md"]),
    ("noise", "Noise and tessellation", ["C8"],
     [("robustness_{experiment}.png", "robustness.rst", {"experiment": "noise"}),
      ("robustness_{experiment}.png", "robustness.rst", {"experiment": "tessellation"})],
     ["robustness_noise.md", "robustness_tessellation.md"]),
    ("timing", "Time against mesh size (Table 1)", ["C11"], [("table1_loglog.png", "table1.rst", {})],
     ["table1.md", "table1_slopes.md", "bench_solvers.md"]),
    ("centring", "Centring about y: heat, P and B of matched support (Figure 6)", ["C12"],
     [("figure6.png", "figure6.rst", {})], ["figure6.md"]),
    ("interpolation", "RBF interpolation (Figure 7)", ["C13"], [("figure7.png", "figure7.rst", {})],
     ["interpolation.md"]),
    ("descriptors", "Descriptors: separation of points, correspondence (Figures 8, 9)", ["C14"],
     [("figure8.png", "figure8.rst", {}), ("correspondence_curves.png", "correspondence_curves.rst", {}),
      ("figure9.png", "figure9.rst", {})],
     ["separation.md", "correspondence_summary.md", "correspondence_meshes.md"]),
    ("datasets", "Data sets", [], [("gallery.png", "gallery.rst", {})], ["datasets.md"]),
    ("hard-meshes", "Hard meshes: every method on slivers, caps, tiny areas, boundaries", [], [],
     ["hard_meshes.md"]),
    ("point-clouds", "Beyond the paper: point clouds against meshes, noise, partial scans", ["B1", "B2"],
     [("point_clouds.png", "point_clouds.rst", {})],
     ["point_clouds.md", "point_clouds_noise.md", "point_clouds_partial.md"]),
    ("graphs", "Beyond the paper: kernels on a graph, semi-supervised classification of the digits",
     ["B3"], [("graphs.png", "graphs.rst", {})], ["graphs_summary.md", "graphs.md"]),
]

_MARKDOWN = MarkdownIt("commonmark").enable("table")


def _cells(line: str) -> int:
    """The cells of a pipe-table row: its ``|`` not escaped as ``\\|``, less the outer two."""
    return len(re.findall(r"(?<!\\)\|", line.strip())) - 1


def markdown_html(text: str, source: str = "Markdown") -> str:
    """``text`` (CommonMark with pipe tables) as HTML, every table checked first.

    Raises
    ------
    ValueError
        Naming ``source`` and the line, if a block of lines starting with ``|`` is not read as a
        table, or a row has more or fewer cells than its header (an unescaped ``|`` in a cell).
    """
    tokens = _MARKDOWN.parse(text)
    tables = [t.map for t in tokens if t.type == "table_open"]
    lines = text.splitlines()
    for number, line in enumerate(lines):
        if line.lstrip().startswith("|") and not any(a <= number < b for a, b in tables):
            raise ValueError(f"{source}, line {number + 1}: not read as a table row: {line[:80]!r}")
    for a, b in tables:
        header = _cells(lines[a])
        for number in range(a, b):
            if _cells(lines[number]) != header:
                raise ValueError(f"{source}, line {number + 1}: {_cells(lines[number])} cells where "
                                 f"the header has {header} (an unescaped '|'?): {lines[number][:80]!r}")
    return _MARKDOWN.renderer.render(tokens, _MARKDOWN.options, {})


def caption_html(path, wildcards: dict) -> str:
    """A caption of ``report/`` as Snakemake's report renders it: Jinja (``snakemake.wildcards``),
    then reStructuredText."""
    text = Environment(undefined=StrictUndefined).from_string(Path(path).read_text()).render(
        snakemake=SimpleNamespace(wildcards=SimpleNamespace(**wildcards)))
    return publish_parts(text, writer="html",
                         settings_overrides={"report_level": 5, "halt_level": 2})["body"]


def _figures(folder: Path, pattern: str, fixed: dict) -> list[tuple[Path, dict]]:
    """The files of ``folder`` matching ``pattern`` with the ``fixed`` wildcards, and each one's
    wildcards; sorted by name."""
    regex = re.escape(pattern)
    for name in re.findall(r"\{(\w+)\}", pattern):
        value = re.escape(fixed[name]) if name in fixed else r"[^/]+"
        regex = regex.replace(re.escape("{" + name + "}"), f"(?P<{name}>{value})")
    found = [(path, re.fullmatch(regex, path.name)) for path in sorted(folder.glob("*.png"))]
    return [(path, match.groupdict()) for path, match in found if match]


def table_html(path: Path) -> str:
    """A results table as HTML: Markdown by :func:`markdown_html`, CSV by pandas."""
    if path.suffix == ".md":
        return markdown_html(path.read_text(), str(path))
    return pd.read_csv(path).to_html(index=False, border=0, float_format=lambda v: f"{v:.4g}",
                                     na_rep="")


def sections(results, figures, captions) -> list[dict]:
    """:data:`SECTIONS` as found in the run: per section its anchor, title, claims, figures
    (anchor, source, caption HTML) and tables (anchor, source, HTML); a section with neither
    figure nor table is left out."""
    results, figures, captions = Path(results), Path(figures), Path(captions)
    found = []
    for anchor, title, claim_ids, figure_specs, table_names in SECTIONS:
        shown = [{"anchor": f"fig-{path.stem}", "src": os.path.relpath(path, results),
                  "name": f"{figures.name}/{path.name}", "caption": Markup(caption_html(captions / rst, w))}
                 for pattern, rst, fixed in figure_specs for path, w in _figures(figures, pattern, fixed)]
        tables = [{"anchor": f"tab-{Path(name).stem}", "src": name,
                   "html": Markup(table_html(results / name))}
                  for name in table_names if (results / name).exists()]
        if shown or tables:
            found.append({"anchor": anchor, "title": title, "claims": claim_ids, "figures": shown,
                          "tables": tables})
    return found


def evidence(claims: pd.DataFrame, found: list[dict]) -> dict:
    """Claim id -> the sections, figures and tables that show it: (anchor, label) lists."""
    links = {cid: {"sections": [], "figures": [], "tables": []} for cid in claims.id}
    for section in found:
        for cid in section["claims"]:
            if cid in links:
                links[cid]["sections"].append((section["anchor"], section["title"]))
                links[cid]["figures"] += [(f["anchor"], Path(f["name"]).stem) for f in section["figures"]]
                links[cid]["tables"] += [(t["anchor"], t["src"]) for t in section["tables"]]
    return links


PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>msk: reproduction of Multiscale Biharmonic Kernels</title>
<style>
body { font: 15px/1.4 system-ui, sans-serif; margin: 0 auto; padding: 0 1.5em 4em; max-width: 1500px;
       color: #222; }
h1 { font-size: 1.3em; margin: 0.4em 0 0.1em; } h2 { margin-top: 2em; border-bottom: 1px solid #ccc; }
p.lead { margin: 0.1em 0 0.5em; font-size: 13px; }
table { border-collapse: collapse; font-size: 13px; }
th, td { border: 1px solid #ddd; padding: 2px 6px; vertical-align: top; text-align: left; }
th { background: #f3f3f3; }
.verdicts td.measured { font-size: 11px; color: #444; }
.verdicts { line-height: 1.15; width: 100%; } .verdicts td.id { white-space: nowrap; }
.verdicts td.verdict { width: 10.5em; } .verdicts td.paper { width: 16%; }
.verdicts td.measured { width: 54%; } .verdicts td.links { font-size: 11px; }
.verdict span { padding: 0 4px; border-radius: 3px; font-weight: 600; display: inline-block; }
.v-reproduced { background: #cdeccd; } .v-reproduced-with-a-difference { background: #fde7b0; }
.v-inconclusive { background: #d4e3f5; }
.v-not-reproduced { background: #f6c4c4; } .v-not-measured { background: #e4e4e4; }
figure { margin: 1.2em 0; } img { max-width: 100%; height: auto; display: block; }
figcaption { font-size: 14px; max-width: 75em; } figcaption .source { color: #666; }
.made { color: #777; font-size: 12px; font-family: system-ui, sans-serif; }
figcaption .made { display: block; }
.stale { background: #fde9c9; padding: 0 4px; float: right; max-width: 34%; font-size: 13px;
         font-weight: normal; line-height: 1.5em; white-space: nowrap; overflow: hidden;
         text-overflow: ellipsis; }
.table { margin: 1em 0; } .scroll { overflow: auto; max-height: 40em; max-width: 100%; }
.table h4 { margin: 0.3em 0; font-weight: normal; font-family: monospace; }
</style></head>
<body>
<h1>{{ stale }}msk: Rustamov, <i>Multiscale Biharmonic Kernels</i> (SGP 2011), reproduced</h1>
<p class="lead">Each claim of the paper beside what this run measured, its verdict computed from the
tables by <code>msk/repro/report.py</code>. {{ run }} Also: <a href="report.md">report.md</a>,
<a href="claims.csv">claims.csv</a>, <a href="manifest.csv">manifest.csv</a> (each file's rule and
commit), <code>report.html</code> (Snakemake's, with runtimes).</p>
{% macro verdicts(id, rows, first) %}<table id="{{ id }}" class="verdicts">
<thead><tr><th>{{ first }}</th><th>verdict</th>
<th>{{ "the paper" if id == "claims" else "the question" }}</th><th>measured</th>
<th>figures and tables</th></tr></thead>
<tbody>
{% for c in rows %}<tr id="claim-{{ c.id }}"><td class="id">{{ c.id }}</td>
<td class="verdict"><span class="v-{{ c.verdict | replace(' ', '-') }}">{{ c.verdict }}</span></td>
<td class="paper">{{ c.paper }}</td><td class="measured">{{ c.measured }}</td>
<td class="links">{% for a, label in c.links.figures + c.links.tables %}
<a href="#{{ a }}">{{ label }}</a>{{ "," if not loop.last }}{% endfor %}</td></tr>
{% endfor %}</tbody></table>{% endmacro %}
{{ verdicts("claims", claims, "claim") }}
{% if beyond %}<h2 id="beyond-the-paper">Beyond the paper</h2>
<p>The paper's future work, the kernels on point clouds and graphs: each question judged like a claim
(<a href="beyond.csv">beyond.csv</a>).</p>
{{ verdicts("beyond", beyond, "question") }}{% endif %}
{% for s in sections %}
<section id="{{ s.anchor }}"><h2>{{ s.title }}{% if s.claims %} ({{ s.claims | join(', ') }}){% endif %}</h2>
{% for f in s.figures %}<figure id="{{ f.anchor }}"><img src="{{ f.src }}" alt="{{ f.name }}">
<figcaption>{% if s.claims %}<b>Supports {% for cid in s.claims %}
<a href="#claim-{{ cid }}">{{ cid }}</a>{{ "," if not loop.last }}{% endfor %}.</b>
{% endif %}<span class="source">{{ f.name }}</span>{{ f.caption }}
<span class="made">{{ f.made }}</span></figcaption></figure>
{% endfor %}{% for t in s.tables %}<div class="table" id="{{ t.anchor }}" data-source="{{ t.src }}">
<h4><a href="{{ t.src }}">{{ t.src }}</a> <span class="made">{{ t.made }}</span></h4>
<div class="scroll">{{ t.html }}</div></div>
{% endfor %}</section>
{% endfor %}
</body></html>
"""


def made_by(manifest: pd.DataFrame | None, results) -> dict:
    """Resolved path -> "rule R at commit C, date D" for every row of ``manifest`` (manifest.csv,
    paths relative to the working directory, :mod:`msk.repro.manifest`)."""
    if manifest is None:
        return {}
    return {Path(row.path).resolve(): f"rule {row.rule} at {str(row.commit)[:10]}, {str(row.date_utc)[:10]}"
            for row in manifest.itertuples(index=False)}


def stale_banner(text: str) -> Markup:
    """The title of a ``STALE.md`` (Markdown ``text``, its first line) as HTML with a link to the
    whole file, for the right of the page's heading: one line at most, whatever the title's length
    (cut short with an ellipsis, whole in the tooltip), so that the verdicts stay on the first
    screen."""
    title = text.strip().splitlines()[0].lstrip("#").strip() if text.strip() else "Stale"
    return Markup('<span class="stale" title="{}"><a href="{}">Why: {}</a> <strong>{}.</strong></span>'
                  ).format(title, STALE, STALE, title)


def page(claims: pd.DataFrame, results, figures, captions, provenance: dict | None = None,
         manifest: pd.DataFrame | None = None, beyond: pd.DataFrame | None = None) -> str:
    """The page: ``claims`` (claims.csv: id, paper, measured, verdict, table), ``beyond``
    (beyond.csv, the same columns: the questions beyond the paper) and :func:`sections` of the
    folders ``results``, ``figures`` and ``captions`` (``report/``); ``provenance`` (as in
    provenance.json) names the run, ``manifest`` (manifest.csv) the rule and commit of each figure
    and table; the title of a ``STALE.md`` in
    ``results`` (:func:`stale_banner`) is shown beside the heading.

    Raises
    ------
    ValueError
        If a verdict is not one of :data:`msk.repro.workflow.VERDICTS`, or a claim's table is not
        on the page.
    """
    beyond = claims.iloc[:0] if beyond is None else beyond
    unknown = (set(claims.verdict) | set(beyond.verdict)) - set(VERDICTS)
    if unknown:
        raise ValueError(f"unknown verdicts {sorted(unknown)}; expected one of {VERDICTS}")
    found = sections(results, figures, captions)
    made = made_by(manifest, results)
    for item in (item for section in found for item in section["figures"] + section["tables"]):
        item["made"] = made.get((Path(results) / item["src"]).resolve(), "")
    links = evidence(pd.concat([claims, beyond]), found)
    shown = {Path(t["src"]).stem for s in found for t in s["tables"]}    # a CSV or its Markdown

    def rows_of(table: pd.DataFrame) -> list[dict]:
        rows = []
        for row in table.fillna("").itertuples():
            missing = [n.strip() for n in row.table.split(",")
                       if n.strip() and Path(n.strip()).stem not in shown]
            if missing:
                raise ValueError(f"{row.id}: its table {', '.join(missing)} is not on the page "
                                 f"(msk.repro.html_report.SECTIONS)")
            rows.append({"id": row.id, "paper": row.paper, "measured": row.measured,
                         "verdict": row.verdict, "links": links[row.id]})
        return rows

    run = ""
    if provenance:
        run = (f"Run of {provenance.get('date_utc', '?')} at commit {str(provenance.get('commit'))[:10]}"
               + (" (with uncommitted changes)" if provenance.get("uncommitted_changes") else "") + ".")
    stale = Path(results) / STALE
    env = Environment(autoescape=True, undefined=StrictUndefined, trim_blocks=False)
    return env.from_string(PAGE).render(claims=rows_of(claims), beyond=rows_of(beyond), sections=found,
                                        run=run,
                                        stale=stale_banner(stale.read_text()) if stale.exists() else "")


def main(snakemake) -> None:
    """Rule ``html_report``: inputs claims, beyond (CSV), provenance (JSON), manifest (CSV); params
    results, figures, captions (folders); output page (HTML)."""
    log = start_log(snakemake)
    claims = pd.read_csv(snakemake.input.claims)
    provenance = json.loads(Path(snakemake.input.provenance).read_text())
    text = page(claims, snakemake.params.results, snakemake.params.figures, snakemake.params.captions,
                provenance, pd.read_csv(snakemake.input.manifest, dtype=str, keep_default_na=False),
                pd.read_csv(snakemake.input.beyond))
    with atomic_path(snakemake.output.page) as tmp:
        Path(tmp).write_text(text)
    log.info("%d claims, %d bytes", len(claims), len(text))

"""The reader's page and the Markdown report (msk.repro.html_report, msk.repro.report): every
Markdown table parses with one cell per column, captions render, the page links each claim to its
figures and tables. The page in a browser: tests/test_report_page.py."""

import re
from pathlib import Path

import matplotlib.image
import numpy as np
import pandas as pd
import pytest

from msk.repro import html_report, report
from msk.repro.html_report import caption_html, markdown_html, page
from msk.repro.table1 import gather
from msk.repro.workflow import VERDICTS, pipe_table, write_table

CAPTIONS = Path(__file__).parents[1] / "report"


def html_rows(html: str) -> list[int]:
    """Cells per row of the HTML tables in ``html``."""
    return [len(re.findall(r"<t[hd][ >]", row)) for row in re.findall(r"<tr>(.*?)</tr>", html, re.S)]


def test_a_pipe_in_a_cell_or_header_stays_in_its_cell():
    table = pd.DataFrame({"mesh": ["a|b", "c"], "|V|": [10, 20], "x": [0.5, 1.5]})
    text = pipe_table(table)
    assert r"\|V\|" in text and r"a\|b" in text
    html = markdown_html(text)
    assert html_rows(html) == [3, 3, 3] and ">|V|</th>" in html and ">a|b</td>" in html


def test_unescaped_pipes_are_an_error_naming_the_line():
    with pytest.raises(ValueError, match=r"t\.md, line 3: 4 cells where the header has 2"):
        markdown_html("| a | b |\n|---|---|\n| max |x| | 1 |\n", "t.md")
    # the |V| header of Table 1 before the fix: the header has a cell too many, no table at all
    with pytest.raises(ValueError, match=r"line 1: not read as a table row"):
        markdown_html("| mesh | |V| |\n|:--|--:|\n| a | 1 |\n", "t.md")


def claims_table(verdict="reproduced"):
    """The 15 claims with a ``|`` in every measured text, as claims.csv holds them."""
    return pd.DataFrame({"id": [c[0] for c in report.CLAIMS], "paper": [c[1] for c in report.CLAIMS],
                         "measured": ["max |QP - limit| = 1e-9"] * len(report.CLAIMS),
                         "verdict": verdict, "table": ["limits.csv"] * len(report.CLAIMS)})


def test_the_markdown_report_renders_every_table(tmp_path):
    results, figures = tmp_path / "results", tmp_path / "figures"
    results.mkdir()
    figures.mkdir()
    write_table(pd.DataFrame({"kind": ["P"], "max |dev|": [1e-9]}), results / "limits.csv",
                results / "limits.md")
    _, markdown, _ = gather([_timings()], 4.0)
    (results / "table1.md").write_text(markdown)
    text = report.report_markdown(claims_table(), results, figures)
    html = markdown_html(text, "report.md")
    rows = html_rows(html)
    # the claims (15 rows and a header of 5 cells), limits (2 rows), Table 1's five tables
    assert rows[:16] == [5] * 16 and rows[16:18] == [2, 2]
    assert html.count("<table>") == 2 + 5 and html.count("reproduced</td>") == 15


def _timings():
    """Table 1's calls on two meshes: every family, method and scale, one second each."""
    rows = []
    for n in (1000, 2000):
        mesh = {"shape": "bunny", "target_vertices": n, "mesh": f"bunny{n}", "vertices": n,
                "stiffness": 1.0, "centre": 0, "status": "ok", "seconds": 1.0, "cpu_seconds": 1.0,
                "cap_seconds": 4.0}
        rows.append(mesh | {"family": "B", "method": "tmax", "scale": np.nan})
        rows += [mesh | {"family": f, "method": m, "scale": s} for f in ("B", "P")
                 for m in ("auto", "clarabel") for s in (0.25, 0.00390625)]
        rows += [mesh | {"family": "heat", "method": m, "scale": s} for m in ("expm", "spectral")
                 for s in (0.25, 0.00390625)]
    return pd.DataFrame(rows)


def test_every_caption_renders_and_the_robustness_captions_differ():
    wildcards = {"figure4.rst": {"mesh": "cow"}}
    for rst in sorted(CAPTIONS.glob("*.rst")):
        if rst.name != "robustness.rst":
            assert "<p>" in caption_html(rst, wildcards.get(rst.name, {})), rst.name
    robustness = {e: caption_html(CAPTIONS / "robustness.rst", {"experiment": e})
                  for e in ("noise", "tessellation", "deformation", "partial")}
    assert len(set(robustness.values())) == 4
    for experiment, claim in (("noise", "C8"), ("tessellation", "C8"), ("deformation", "C6"),
                              ("partial", "C5")):
        assert f"Claim {claim}" in robustness[experiment]
        assert f"results/robustness_{experiment}.md" in robustness[experiment]
    with pytest.raises(Exception, match="experiment"):
        caption_html(CAPTIONS / "robustness.rst", {})


def run_folder(tmp_path):
    """A results folder with limits and the noise robustness table, and a figures folder with
    Figure 2 and the noise plot."""
    results, figures = tmp_path / "results", tmp_path / "paper_figures"
    results.mkdir()
    figures.mkdir()
    write_table(pd.DataFrame({"kind": ["P"], "max |dev|": [1e-9]}), results / "limits.csv",
                results / "limits.md")
    write_table(pd.DataFrame({"sigma": [0.1], "rms_support": [0.01]}), results / "robustness_noise.csv",
                results / "robustness_noise.md")
    for name in ("figure2.png", "robustness_noise.png"):
        matplotlib.image.imsave(figures / name, np.zeros((4, 6, 3)))
    return results, figures


def test_the_page_links_each_claim_to_its_figures_and_tables(tmp_path):
    results, figures = run_folder(tmp_path)
    claims = claims_table()
    claims.loc[claims.id == "C8", "table"] = "robustness_noise.csv"
    text = page(claims, results, figures, CAPTIONS, {"commit": "0123456789abc", "date_utc": "today"})
    assert len(re.findall(r'<tr id="claim-C\d+">', text)) == 15
    assert text.count('<span class="v-reproduced">reproduced</span>') == 15
    # C8's row links the noise figure and table, which are on the page under it
    row = re.search(r'<tr id="claim-C8">(.*?)</tr>', text, re.S).group(1)
    assert 'href="#fig-robustness_noise"' in row and 'href="#tab-robustness_noise"' in row
    figure = re.search(r'<figure id="fig-robustness_noise">(.*?)</figure>', text, re.S).group(1)
    assert 'src="../paper_figures/robustness_noise.png"' in figure
    assert 'Supports \n<a href="#claim-C8">C8</a>.' in figure and "Claim C8 (robust to noise)" in figure
    assert '<figure id="fig-figure2">' in text and 'id="tab-limits" data-source="limits.md"' in text
    # max |dev| is one header cell
    assert ">max |dev|</th>" in text and "commit 0123456789" in text
    # no section for what the run did not make
    assert 'id="timing"' not in text and 'id="limits"' in text


@pytest.mark.parametrize("verdict", VERDICTS)
def test_every_verdict_has_its_colour(tmp_path, verdict):
    results, figures = run_folder(tmp_path)
    text = page(claims_table(verdict=verdict), results, figures, CAPTIONS)
    css_class = "v-" + verdict.replace(" ", "-")
    assert text.count(f'<span class="{css_class}">{verdict}</span>') == 15
    assert re.search(rf"\.{css_class} {{ background: #[0-9a-f]{{6}}; }}", text)


def test_the_page_refuses_an_unknown_verdict_or_a_claim_whose_table_is_missing(tmp_path):
    results, figures = run_folder(tmp_path)
    with pytest.raises(ValueError, match="unknown verdicts"):
        page(claims_table(verdict="sort of"), results, figures, CAPTIONS)
    claims = claims_table()
    claims.loc[claims.id == "C11", "table"] = "table1.md"
    with pytest.raises(ValueError, match="C11: its table table1.md is not on the page"):
        page(claims, results, figures, CAPTIONS)


def test_every_claim_is_in_a_section_and_every_section_table_is_a_results_table():
    in_sections = {cid for _, _, ids, _, _ in html_report.SECTIONS for cid in ids}
    assert in_sections == {c[0] for c in report.CLAIMS + report.BEYOND}
    claimed = {Path(n.strip()).stem for c in report.CLAIMS + report.BEYOND for n in c[3]}
    shown = {Path(n).stem for *_, tables in html_report.SECTIONS for n in tables}
    assert claimed <= shown


def test_the_questions_beyond_the_paper_have_their_own_table_with_links(tmp_path):
    results, figures = run_folder(tmp_path)
    write_table(pd.DataFrame({"mesh": ["cow"], "error_rms": [0.02]}), results / "point_clouds.csv",
                results / "point_clouds.md")
    beyond = pd.DataFrame({"id": ["B1"], "paper": ["clouds converge"], "measured": ["2 %"],
                           "verdict": ["reproduced with a difference"], "table": ["point_clouds.md"]})
    text = page(claims_table(), results, figures, CAPTIONS, beyond=beyond)
    table = text[text.index('<table id="beyond"'):]
    table = table[:table.index("</table>")]
    assert len(re.findall(r'<tr id="claim-B\d">', table)) == 1 and "reproduced with a difference" in table
    assert '<a href="#tab-point_clouds">point_clouds.md</a>' in table
    assert len(re.findall(r'<tr id="claim-C\d+">', text)) == 15        # the claims' table unchanged
    with pytest.raises(ValueError, match="B1: its table graphs.md is not on the page"):
        page(claims_table(), results, figures, CAPTIONS, beyond=beyond.assign(table="graphs.md"))


def test_beyond_questions_without_their_tables_are_not_measured(tmp_path):
    found = report.claims(tmp_path, report.BEYOND)
    assert found.id.tolist() == ["B1", "B2", "B3"] and (found.verdict == "not measured").all()


def test_a_stale_folder_shows_the_title_of_its_stale_file_and_links_the_rest(tmp_path):
    results, figures = run_folder(tmp_path)
    (results / "STALE.md").write_text("# Stale: made at abc1234\n\nThree commits change `msk/`.\n\n"
                                      "- **first commit.** what it changed\n\n"
                                      "| a | b |\n|---|---|\n| 1 | 2 |\n")
    text = page(claims_table(), results, figures, CAPTIONS)
    banner = re.search(r'<span class="stale" title="Stale: made at abc1234">(.*?)</span>', text,
                       re.S).group(1)
    assert "<strong>Stale: made at abc1234.</strong>" in banner and '<a href="STALE.md">' in banner
    assert "Three commits" not in banner and "first commit" not in banner and "<table>" not in banner
    # the banner comes before the verdicts
    assert text.index('class="stale"') < text.index('id="claims"')
    (results / "STALE.md").unlink()
    assert 'class="stale"' not in page(claims_table(), results, figures, CAPTIONS)

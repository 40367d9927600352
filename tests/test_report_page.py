"""The reader's page (results/index.html) as a reader opens it: headless Chromium (Debian's
``chromium``) loads a copy of the page with a measuring script added, and the DOM it dumps holds the
measurements; a screenshot of the first screen goes beside the page (``index-first-screen.png``).

The page is ``$MSK_REPORT`` (CI: the smoke run's; the test fails if it is missing), else
``results/index.html`` if a run wrote it; without either the test is skipped.
"""

import html
import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import matplotlib.image
import pytest

from msk.repro.workflow import VERDICTS

ROOT = Path(__file__).parents[1]
WINDOW = (1280, 1000)

MEASURE = """<script>
window.addEventListener("load", () => {
  const box = e => { const r = e.getBoundingClientRect();
    return {top: r.top + scrollY, bottom: r.bottom + scrollY, left: r.left, right: r.right}; };
  const out = {
    viewport: [innerWidth, innerHeight], page_width: document.documentElement.scrollWidth,
    claims: [...document.querySelectorAll("#claims tbody tr")].map(tr => ({
      id: tr.cells[0].textContent.trim(), verdict: tr.querySelector(".verdict").textContent.trim(),
      verdict_box: box(tr.querySelector(".verdict span")),
      links: [...tr.querySelectorAll("a")].map(a => a.getAttribute("href"))})),
    images: [...document.images].map(img => ({src: img.getAttribute("src"), complete: img.complete,
      natural: [img.naturalWidth, img.naturalHeight], box: box(img)})),
    tables: [...document.querySelectorAll(".table")].map(d => ({source: d.dataset.source,
      tables: d.querySelectorAll("table").length, rows: d.querySelectorAll("tr").length})),
    ids: [...document.querySelectorAll("[id]")].map(e => e.id),
    captions: [...document.querySelectorAll("figcaption")].map(c => c.textContent),
  };
  const pre = document.createElement("pre");
  pre.id = "measured";
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
});
</script>
"""


def report_page() -> Path:
    given = os.environ.get("MSK_REPORT")
    if given:
        if not Path(given).is_file():
            pytest.fail(f"MSK_REPORT={given}: no such report (run the workflow first)")
        return Path(given)
    default = ROOT / "results" / "index.html"
    if not default.is_file():
        pytest.skip("no results/index.html (make reproduce writes it; CI sets MSK_REPORT)")
    return default


def chromium(*args) -> str:
    browser = shutil.which("chromium")
    if browser is None:
        pytest.fail("no chromium on PATH (Debian's package chromium; the Makefile installs it)")
    run = subprocess.run([browser, "--headless=new", "--disable-gpu", "--no-sandbox", "--hide-scrollbars",
                          f"--window-size={WINDOW[0]},{WINDOW[1]}", *args],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    return run.stdout


@pytest.fixture(scope="module")
def measured():
    """(page, what the measuring script found in Chromium)."""
    path = report_page()
    probe = path.with_name(".index-measure.html")     # beside the page: the same relative links
    probe.write_text(path.read_text().replace("</body>", MEASURE + "</body>"))
    try:
        dom = chromium("--virtual-time-budget=20000", "--dump-dom", probe.resolve().as_uri())
    finally:
        probe.unlink()
    found = re.search(r'<pre id="measured">(.*?)</pre>', dom, re.S)
    assert found, "the measuring script did not run: " + dom[-500:]
    return path, json.loads(html.unescape(found.group(1)))


def test_fifteen_claims_each_with_a_verdict_on_the_first_screen(measured):
    _, m = measured
    assert [c["id"] for c in m["claims"]] == [f"C{i}" for i in range(1, 16)]
    assert all(c["verdict"] in VERDICTS for c in m["claims"]), [c["verdict"] for c in m["claims"]]
    # all fifteen verdicts visible without a click or a scroll
    height = m["viewport"][1]
    assert max(c["verdict_box"]["bottom"] for c in m["claims"]) <= height


def test_every_claim_links_to_its_figures_and_tables_on_the_page(measured):
    _, m = measured
    ids = set(m["ids"])
    for claim in m["claims"]:
        targets = [a[1:] for a in claim["links"] if a.startswith("#")]
        assert targets, f"{claim['id']} links to nothing"
        assert set(targets) <= ids, (claim["id"], set(targets) - ids)


def test_every_image_loaded_and_fully_inside_the_page(measured):
    path, m = measured
    assert m["images"], "no figure on the page"
    width = m["viewport"][0]
    assert m["page_width"] <= width, f"the page is {m['page_width']} px wide in a {width}-px window"
    for img in m["images"]:
        assert img["complete"] and img["natural"][0] > 0, f"{img['src']} did not load"
        box = img["box"]
        assert box["top"] >= 0 and box["left"] >= 0 and box["right"] <= width, (img["src"], box)
        # shown whole: at its aspect ratio, not cropped
        shown = (box["bottom"] - box["top"]) / (box["right"] - box["left"])
        assert abs(shown - img["natural"][1] / img["natural"][0]) < 0.01, img["src"]
    # every figure of the run is on the page
    folders = {(path.parent / img["src"]).resolve().parent for img in m["images"]}
    assert len(folders) == 1
    on_page = {(path.parent / img["src"]).resolve().name for img in m["images"]}
    assert {p.name for p in folders.pop().glob("*.png")} == on_page


def test_every_table_a_caption_names_is_on_the_page(measured):
    _, m = measured
    tables = {Path(t["source"]).stem: t for t in m["tables"]}
    assert all(t["tables"] >= 1 and t["rows"] >= 2 for t in m["tables"]), m["tables"]
    named = {Path(n).stem for caption in m["captions"] for n in re.findall(r"results/([\w.-]+)\.(?:csv|md)",
                                                                             caption)}
    assert named, "no caption names a table"
    assert named <= tables.keys(), named - tables.keys()


def test_a_screenshot_of_the_first_screen_beside_the_page(measured):
    path, _ = measured
    shot = path.with_name("index-first-screen.png")
    chromium(f"--screenshot={shot}", path.resolve().as_uri())
    assert matplotlib.image.imread(shot).shape[:2] == (WINDOW[1], WINDOW[0])

"""Rule report: each claim of the paper beside what the tables measured, with a verdict by code.

Writes results/claims.csv (id, verdict, measured) and results/report.md. A claim whose table is
not produced by this config says so ("not measured").
"""

import os
from pathlib import Path

import pandas as pd

from msk.io import atomic_path
from msk.workflow import start_log, write_table

log = start_log(snakemake)  # noqa: F821
RESULTS = Path(snakemake.params.results)  # noqa: F821
FIGURES = Path(snakemake.params.figures)  # noqa: F821
REPRODUCED, DIFFERENT, NOT = "reproduced", "reproduced with a difference", "not reproduced"


def table(name: str) -> pd.DataFrame | None:
    path = RESULTS / name
    return pd.read_csv(path) if path.exists() else None


def c1():
    growth = table("support_growth.csv")
    if growth is None:
        return None
    small = growth[growth.scale <= 0.1].groupby("kind").support_area_fraction.max()
    text = "; ".join(f"{k}: support at most {f:.0%} of the area for t <= t_max/10"
                     for k, f in small.items())
    return (REPRODUCED if (small < 1).all() else NOT), text, "support_growth.csv"


def c2():
    growth = table("support_growth.csv")
    if growth is None:
        return None
    eps = growth.eps.iloc[0]
    by_kind = {k: (int((p.outside_two_ring > 0).sum()), int((p.lost_vertices > 0).sum()), len(p))
               for k, p in growth.groupby("kind")}
    outside = by_kind["prebiharmonic"][0]
    text = "; ".join(f"{k}: from t to t(1 + {eps:g}), {o} of {n} steps leave the two-ring "
                     f"({lost} drop a vertex)" for k, (o, lost, n) in by_kind.items())
    return (REPRODUCED if outside == 0 else NOT), text, "support_growth.csv"


def limit_claim(kind: str, paper_value: float | None):
    limits = table("limits.csv")
    if limits is None:
        return None
    part = limits[limits.kind == kind]
    above = part[part.scale > 1].max_abs_deviation.max()
    at = part[part.scale == 1].max_abs_deviation.max()
    text = (f"max |QP - limit| = {above:.1e} just above t_max (t = 1.05 t_max), "
            f"{at:.1e} at t = t_max exactly (degenerate QP)")
    if paper_value is not None:
        text += f"; paper: {paper_value:.0e}"
    if above <= 1e-5:  # the solver's precision on these QPs (see solver_agreement.csv)
        return (REPRODUCED if at <= 1e-5 else DIFFERENT), text, "limits.csv"
    return NOT, text, "limits.csv"


def c7():
    agreement = table("solver_agreement.csv")
    if agreement is None:
        return None
    own = agreement[agreement.solver == agreement.certified_by]
    worst = own.max_abs_diff_vs_clarabel.max()
    fell_back = agreement[agreement.solver != agreement.certified_by]
    text = (f"{len(own)} certified solves by {own.solver.nunique()} solvers agree with Clarabel to "
            f"{worst:.1e}; {len(fell_back)} solves fell back to Clarabel (not certified alone)")
    return (REPRODUCED if worst <= 1e-5 else NOT), text, "solver_agreement.csv"


def c9():
    agreement = table("solver_agreement.csv")
    if agreement is None:
        return None
    exact = agreement[(agreement.formulation == "exact") & (agreement.kind == "prebiharmonic")]
    low = exact.min_value.min()
    text = f"min of the exact-form P_t = {low:.2e} (kernels are 1 at y)"
    verdict = REPRODUCED if low >= -0.01 else (DIFFERENT if low >= -0.05 else NOT)
    return verdict, text, "solver_agreement.csv"


def c10():
    one_d = table("figure2_1d.csv")
    if one_d is None:
        return None
    ratio_error = (one_d.width_ratio / one_d.expected_ratio - 1).abs().max()
    diff = one_d.max_abs_diff_stretched.max()
    text = (f"support width ratio off by {ratio_error:.1%} at most; max |K_2t - stretched K_t| = "
            f"{diff:.1e}")
    return (REPRODUCED if ratio_error <= 0.02 and diff <= 5e-3 else NOT), text, "figure2_1d.csv"


def c15():
    growth = table("support_growth.csv")
    if growth is None:
        return None
    worst = growth.kkt_worst.max()
    text = (f"every kernel certified: worst KKT residual {worst:.1e} over {len(growth)} kernels "
            "(f_y = 1, integral of B_t, budget and stationarity all inside it)")
    return (REPRODUCED if worst <= 1e-5 else NOT), text, "support_growth.csv"


# --- robustness claims (C5, C6, C8) ---
# --- application claims (C13, C14) ---
# --- timing claims (C11, C12) ---


CLAIMS = [
    ("C1", "local support: kernels vanish away from y for t < t_max", c1),
    ("C2", "gradual support: grows with t, through two-rings (P)", c2),
    ("C3", "P: t_max = Area and P_t = 1 beyond", lambda: limit_claim("prebiharmonic", None)),
    ("C4", "B: t >= t_max gives G(., y)/G(y, y) (paper: max difference 4e-7)",
     lambda: limit_claim("biharmonic", 4e-7)),
    ("C5", "partial model: kernel on a part containing its support equals the whole", None),
    ("C6", "intrinsic: invariant to isometries", None),
    ("C7", "unique solution: different solvers agree", c7),
    ("C8", "robust to noise and tessellation (50K to 5K vertices)", None),
    ("C9", "P_t is never noticeably negative", c9),
    ("C10", "1D: the kernel for 2t is the kernel for t stretched twice", c10),
    ("C11", "time about linear in mesh size; heat by expm slows at small t", None),
    ("C12", "P forgets y at large t like heat; B keeps isocontours centred on y", None),
    ("C13", "RBF interpolation with P_t at t = Area/m reproduces the anchors", None),
    ("C14", "B descriptors distinguish points better than heat; two landmarks give a dense map",
     None),
    ("C15", "B_t integrates to zero; P_t is 1 at y and nonnegative", c15),
]

# the Markdown tables of the report, in order: (file in results/, section title)
TABLES = [
    ("limits.md", "Limits (C3, C4)"),
    ("solver_agreement.md", "Solvers (C7, C9)"),
    ("figure2_1d.md", "1D stretching (C10)"),
    # --- robustness tables ---
    # --- application tables ---
    # --- timing tables ---
    ("datasets.md", "Data sets"),
]

rows = []
for claim_id, statement, measure in CLAIMS:
    found = measure() if measure is not None else None
    verdict, measured, source = found if found else ("not measured", "no table in this config", "")
    rows.append({"id": claim_id, "paper": statement, "measured": measured, "verdict": verdict,
                 "table": source})
    log.info("%s: %s", claim_id, verdict)
claims = pd.DataFrame(rows)
write_table(claims, snakemake.output.claims)  # noqa: F821

sections = ["# msk reproduction report", "",
            "Each claim of Rustamov, *Multiscale Biharmonic Kernels* (SGP 2011), beside what this "
            "run measured. Verdicts are computed from the tables by `experiments/report.py`; "
            "provenance (commit, config, machine) is in `provenance.json`.", "",
            "## Claims", "", claims.to_markdown(index=False), ""]
for name, title in TABLES:
    if (RESULTS / name).exists():
        sections += [f"## {title}", "", (RESULTS / name).read_text(), ""]
sections += ["## Figures", ""]
for png in sorted(FIGURES.glob("*.png")):
    sections += [f"![{png.stem}]({os.path.relpath(png, RESULTS)})", ""]
with atomic_path(snakemake.output.report) as tmp:  # noqa: F821
    Path(tmp).write_text("\n".join(sections))

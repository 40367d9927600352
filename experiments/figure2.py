"""Rule figure2: P_t and B_t in 1D at two budgets t and 2t (the paper's Figure 2), and the C10 check."""

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from msk.certificate import SUPPORT_TOL
from msk.kernel import kernel
from msk.repro.workflow import save_figure, start_log, write_table
from msk.shapes import Path1D

log = start_log(snakemake)  # noqa: F821
cfg = snakemake.params.cfg  # noqa: F821
path = Path1D(n=cfg["n"], length=2.0)
y = path.n // 2
fig = Figure(figsize=(9, 3.4))
axes = fig.subplots(1, 2, sharey=True)
rows = []
for ax, kind in zip(axes, ["prebiharmonic", "biharmonic"]):
    curves = {}
    for t in cfg["t"]:
        k = kernel(path, y, kind, t=t, solver="clarabel")
        curves[t] = k.values
        ax.plot(path.x, k.values, label=f"t = {t:g}")
    ax.axhline(0, color="0.7", lw=0.8)
    ax.set_title(f"{'P' if kind == 'prebiharmonic' else 'B'}_t(x, 0) on a 1D path ({path.n} nodes)")
    ax.set_xlabel("x")
    ax.legend()
    t1, t2 = cfg["t"]
    stretched = np.interp(path.x * t1 / t2, path.x, curves[t1])
    width = {t: np.ptp(path.x[np.abs(v) > SUPPORT_TOL]) for t, v in curves.items()}
    rows.append({"kind": kind, "t1": t1, "t2": t2, "nodes": path.n,
                 "support_width_t1": width[t1], "support_width_t2": width[t2],
                 "width_ratio": width[t2] / width[t1], "expected_ratio": t2 / t1,
                 "max_abs_diff_stretched": float(np.abs(curves[t2] - stretched).max())})
    log.info("%s", rows[-1])
save_figure(fig, snakemake.output.figure)  # noqa: F821
write_table(pd.DataFrame(rows), snakemake.output.csv, snakemake.output.md)  # noqa: F821

"""Rule check_verdicts: fail if a claim's verdict is worse than in a baseline report (CI)."""

import pandas as pd

from msk.io import atomic_path
from msk.repro.workflow import start_log, verdict_regressions

log = start_log(snakemake)  # noqa: F821
baseline = pd.read_csv(snakemake.input.baseline)  # noqa: F821
current = pd.read_csv(snakemake.input.current)  # noqa: F821
unchecked = snakemake.params.unchecked  # noqa: F821
regressed = verdict_regressions(baseline, current, unchecked=unchecked)
for line in regressed:
    log.error("verdict regressed: %s", line)
if regressed:
    raise SystemExit(f"{len(regressed)} claim verdicts regressed from {snakemake.input.baseline}: "  # noqa: F821
                     + "; ".join(regressed))
with atomic_path(snakemake.output[0]) as tmp:  # noqa: F821
    with open(tmp, "w") as fh:
        fh.write(f"{len(baseline) - len(unchecked)} claims, none worse than in "
                 f"{snakemake.input.baseline}; not checked: {', '.join(unchecked) or 'none'}\n")  # noqa: F821
log.info("%d claims checked against %s", len(baseline), snakemake.input.baseline)  # noqa: F821

"""Rule app_correspondence: maps from landmark descriptors on every pair, Princeton-protocol error (C14)."""

from msk.repro.applications import app_correspondence_main

app_correspondence_main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)

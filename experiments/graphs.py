"""Rule graphs: the kernels as similarities for semi-supervised classification on a kNN graph."""

from msk.repro.graphs import graphs_main

graphs_main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)

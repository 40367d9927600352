# The kernels on a graph (issue 19, the paper's future work): semi-supervised classification of
# scikit-learn's digits on their kNN graph, P_t, B_t and heat against label spreading and 1-NN.

GRAPHS = config["graphs"]

PRODUCTS += [
    f"{RESULTS}/graphs.csv",
    f"{RESULTS}/graphs.md",
    f"{RESULTS}/graphs_summary.csv",
    f"{RESULTS}/graphs_summary.md",
    f"{FIGURES}/graphs.png",
]


rule graphs:
    """Accuracy of RBF interpolation of one-hot labels with the kernels on the digits' kNN graph,
    against label spreading and the nearest labelled point, per labels per class and seed."""
    output:
        csv=f"{RESULTS}/graphs.csv",
        md=f"{RESULTS}/graphs.md",
        summary=f"{RESULTS}/graphs_summary.csv",
        summary_md=f"{RESULTS}/graphs_summary.md",
        figure=report(f"{FIGURES}/graphs.png", caption="../report/graphs.rst", category="Graphs"),
    params:
        code=CODE["experiments/graphs.py"],
        cfg=GRAPHS,
    threads: 1
    resources:
        mem_mb=2000,
        runtime=60,
    benchmark:
        f"{WORK}/benchmarks/graphs.tsv",
    log:
        f"{LOGS}/graphs.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/graphs.py"

# Timing and the comparison with the heat kernel: Table 1 (C11), Figure 6 (C12), and the solver
# benchmark of issue 4 (results/bench_solvers.csv, when the config turns it on).
import sys

T1 = config["table1"]
FIG6 = config["figure6"]
T1_MESHES = [f"{WORK}/table1/{s['shape']}_{n}.csv" for s in T1["series"] for n in s["sizes"]]

PRODUCTS += [
    f"{RESULTS}/table1.csv",
    f"{RESULTS}/table1.md",
    f"{RESULTS}/table1_slopes.csv",
    f"{RESULTS}/table1_slopes.md",
    f"{FIGURES}/table1_loglog.png",
    f"{FIGURES}/figure6.png",
    f"{RESULTS}/figure6.csv",
    f"{RESULTS}/figure6_summary.csv",
    f"{RESULTS}/figure6.md",
]
if config["bench_solvers"]:
    PRODUCTS += [f"{RESULTS}/bench_solvers.csv", f"{RESULTS}/bench_solvers.md"]


rule table1_time:
    """Every Table 1 method on one mesh (one shape at about n vertices), all in this one job."""
    input:
        human=lambda w: human_input(w.shape.startswith("human")),
    output:
        f"{WORK}/table1/{{shape}}_{{n}}.csv",
    wildcard_constraints:
        n=r"\d+",
    params:
        code=CODE["experiments/table1_time.py"],
        cfg=T1,
        laplacian=config["laplacian"],
    threads: 1
    resources:
        mem_mb=4000,
        runtime=120,
        slurm_extra="--exclusive",
    benchmark:
        f"{WORK}/benchmarks/table1_time/{{shape}}_{{n}}.tsv",
    log:
        f"{LOGS}/table1_time/{{shape}}_{{n}}.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/table1_time.py"


rule table1_gather:
    """Table 1 beside the paper's, log-log slopes, and the plot of time against |V|."""
    input:
        T1_MESHES,
    output:
        csv=f"{RESULTS}/table1.csv",
        md=f"{RESULTS}/table1.md",
        slopes=f"{RESULTS}/table1_slopes.csv",
        slopes_md=f"{RESULTS}/table1_slopes.md",
        figure=report(f"{FIGURES}/table1_loglog.png", caption="../report/table1.rst", category="Timing",
                        subcategory="Table 1 (C11)"),
    params:
        code=CODE["experiments/table1_gather.py"],
        cap=T1["cap_seconds"],
    log:
        f"{LOGS}/table1_gather.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/table1_gather.py"


rule figure6:
    """Heat kernel, P_t and B_t of matched support area; drift and circularity about y (C12)."""
    input:
        mesh=f"{WORK}/meshes/{FIG6['mesh']}.npz",
    output:
        figure=report(f"{FIGURES}/figure6.png", caption="../report/figure6.rst", category="Kernels",
                      subcategory="Centring (C12)"),
        csv=f"{RESULTS}/figure6.csv",
        summary=f"{RESULTS}/figure6_summary.csv",
        md=f"{RESULTS}/figure6.md",
    params:
        code=CODE["experiments/figure6.py"],
        cfg=FIG6,
        size=config["render"]["size"],
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    benchmark:
        f"{WORK}/benchmarks/figure6.tsv",
    log:
        f"{LOGS}/figure6.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/figure6.py"


rule bench_solvers:
    """Issue 4's benchmark (benchmarks/bench_solvers.py) on the 28K bunny: auto against Clarabel."""
    output:
        csv=f"{RESULTS}/bench_solvers.csv",
        md=f"{RESULTS}/bench_solvers.md",
    params:
        code=CODE["benchmarks/bench_solvers.py"],
        out=f"{WORK}/bench_solvers",
        python=sys.executable,
    threads: 1
    resources:
        mem_mb=2000,
        runtime=180,
        slurm_extra="--exclusive",
    benchmark:
        f"{WORK}/benchmarks/bench_solvers.tsv",
    log:
        f"{LOGS}/bench_solvers.log",
    conda:
        "../envs/msk.yaml"
    shell:
        "{params.python} benchmarks/bench_solvers.py --out {params.out} --results {output.csv} "
        "--results-md {output.md} > {log} 2>&1"

# Kernels on mesh variants against the original's: noise, tessellation, deformation, partial models
# (Figure 5; claims C5, C6, C8). One job per variant ("shard"), then one table and plot per experiment.

include: "robustness_shards.smk"


PRODUCTS += [f"{RESULTS}/robustness_{e}.{ext}" for e in EXPERIMENTS for ext in ("csv", "md")]
PRODUCTS += [f"{FIGURES}/robustness_{e}.png" for e in EXPERIMENTS]
PRODUCTS += [f"{FIGURES}/figure5.png"]


wildcard_constraints:
    experiment="|".join(EXPERIMENTS),
    variant=r"[A-Za-z0-9.\-]+",


rule resampled_mesh:
    """<mesh>-sub<n>: the mesh subdivided (midpoint) past n vertices, then decimated to n."""
    input:
        f"{WORK}/meshes/{{base}}.npz",
    output:
        f"{WORK}/meshes/{{base}}-sub{{n}}.npz",
    wildcard_constraints:
        base=r"[a-z0-9-]+?",
        n=r"\d+",
    params:
        code=CODE["experiments/robustness_resample.py"],
    threads: 1
    resources:
        mem_mb=4000,
        runtime=30,
    benchmark:
        f"{WORK}/benchmarks/resampled_mesh/{{base}}-sub{{n}}.tsv",
    log:
        f"{LOGS}/resampled_mesh/{{base}}-sub{{n}}.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/robustness_resample.py"


ruleorder: resampled_mesh > prepare_mesh


rule robustness_variant:
    """One variant of one experiment: its kernels at the original's scales (or budgets t), measured
    against the original's cached kernels."""
    input:
        mesh=lambda wc: f"{WORK}/meshes/{SHARDS[wc.experiment, wc.variant]['mesh']}.npz",
        references=lambda wc: _references(SHARDS[wc.experiment, wc.variant]),
        human=lambda wc: human_input(SHARDS[wc.experiment, wc.variant]["variant"]["type"] == "pose"),
    output:
        csv=f"{WORK}/robustness/{{experiment}}/{{variant}}.csv",
        family=f"{WORK}/robustness/{{experiment}}/{{variant}}.npz",
    params:
        code=CODE["experiments/robustness_variant.py"],
        shard=lambda wc: SHARDS[wc.experiment, wc.variant],
    threads: 1
    resources:
        mem_mb=4000,
        runtime=60,
    benchmark:
        f"{WORK}/benchmarks/robustness_variant/{{experiment}}_{{variant}}.tsv",
    log:
        f"{LOGS}/robustness_variant/{{experiment}}_{{variant}}.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/robustness_variant.py"


rule robustness_table:
    """One experiment's variants in one table (tidy CSV and Markdown) and its plot."""
    input:
        lambda wc: _shard_files(wc.experiment, "csv"),
    output:
        csv=f"{RESULTS}/robustness_{{experiment}}.csv",
        md=f"{RESULTS}/robustness_{{experiment}}.md",
        plot=report(f"{FIGURES}/robustness_{{experiment}}.png", caption="../report/robustness.rst",
                    category="Robustness", subcategory="{experiment}"),
    params:
        code=CODE["experiments/robustness_table.py"],
    log:
        f"{LOGS}/robustness_table/{{experiment}}.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/robustness_table.py"


rule figure5:
    """Original and variant side by side, same colours and isolines: noise, tessellation,
    deformation, partial model."""
    input:
        meshes=[f"{WORK}/meshes/{SHARDS[p['experiment'], p['variant']]['mesh']}.npz"
                for p in ROB["figure5"]],
        references=[kernel_file(SHARDS[p["experiment"], p["variant"]]["mesh"], p["kind"], p["scale"],
                                SHARDS[p["experiment"], p["variant"]]["y"]) for p in ROB["figure5"]],
        families=[f"{WORK}/robustness/{p['experiment']}/{p['variant']}.npz" for p in ROB["figure5"]],
    output:
        report(f"{FIGURES}/figure5.png", caption="../report/figure5.rst", category="Robustness",
               subcategory="Figure 5 (C5, C6, C8)"),
    params:
        code=CODE["experiments/figure5.py"],
        panels=ROB["figure5"],
        size=config["render"]["size"],
    threads: 1
    resources:
        mem_mb=2000,
        runtime=15,
    log:
        f"{LOGS}/figure5.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/figure5.py"

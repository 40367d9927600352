# Meshes, kernels and the figures and tables about them: Figures 1, 2, 4 and the gallery;
# claims C1-C4, C7, C9, C10, C15.

FIG1 = config["figure1"]
FIG4 = config["figure4"]
FIG1_KERNELS = [kernel_file(FIG1["mesh"], "biharmonic", s, FIG1["y"]) for s in FIG1["scales"]]


PRODUCTS += [
    f"{RESULTS}/datasets.csv",
    f"{RESULTS}/datasets.md",
    f"{FIGURES}/gallery.png",
    f"{FIGURES}/figure1.png",
    f"{RESULTS}/figure1_supports.csv",
    f"{FIGURES}/figure2.png",
    f"{RESULTS}/figure2_1d.csv",
    f"{RESULTS}/figure2_1d.md",
    *[f"{FIGURES}/figure4_{m}.png" for m in FIG4["meshes"]],
    f"{RESULTS}/limits.csv",
    f"{RESULTS}/limits.md",
    f"{RESULTS}/solver_agreement.csv",
    f"{RESULTS}/solver_agreement.md",
    f"{RESULTS}/support_growth.csv",
]


rule prepare_mesh:
    """Load a data set by name, or one of the config's own meshes from its file, with the run's
    Laplacian; validate it and store its arrays."""
    input:
        own=lambda w: [OWN_MESHES[w.name]["path"]] if w.name in OWN_MESHES else [],
        human=lambda w: human_input(w.name.startswith("human")),
    output:
        f"{WORK}/meshes/{{name}}.npz",
    params:
        code=CODE["experiments/prepare_mesh.py"],
        laplacian=config["laplacian"],
        path=lambda w: OWN_MESHES[w.name]["path"] if w.name in OWN_MESHES else "",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=15,
    log:
        f"{LOGS}/prepare_mesh/{{name}}.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/prepare_mesh.py"


rule export_mesh:
    """A data set written to a mesh file (.ply), e.g. to try the config's own meshes by path."""
    output:
        f"{WORK}/exported/{{name}}.ply",
    params:
        code=CODE["experiments/export_mesh.py"],
    threads: 1
    resources:
        mem_mb=2000,
        runtime=15,
    log:
        f"{LOGS}/export_mesh/{{name}}.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/export_mesh.py"


rule datasets_table:
    """One row per mesh: sizes, area, topology."""
    input:
        expand(f"{WORK}/meshes/{{name}}.npz", name=config["gallery"]),
    output:
        csv=f"{RESULTS}/datasets.csv",
        md=f"{RESULTS}/datasets.md",
    params:
        code=CODE["experiments/datasets_table.py"],
    log:
        f"{LOGS}/datasets_table.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/datasets_table.py"


rule gallery:
    """Every data set, shaded, in one figure."""
    input:
        expand(f"{WORK}/meshes/{{name}}.npz", name=config["gallery"]),
    output:
        report(f"{FIGURES}/gallery.png", caption="../report/gallery.rst", category="Data sets"),
    params:
        code=CODE["experiments/gallery.py"],
        size=config["render"]["size"],
    threads: 1
    resources:
        mem_mb=2000,
        runtime=15,
    log:
        f"{LOGS}/gallery.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/gallery.py"


rule kernel:
    """One kernel column, cached: changing a figure does not recompute kernels."""
    input:
        f"{WORK}/meshes/{{mesh}}.npz",
    output:
        f"{WORK}/kernels/{{mesh}}/{{kind}}_y{{y}}_s{{scale}}.npz",
    params:
        code=CODE["experiments/kernel.py"],
        solver=config["solver"],
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    benchmark:
        f"{WORK}/benchmarks/kernel/{{mesh}}_{{kind}}_y{{y}}_s{{scale}}.tsv",
    log:
        f"{LOGS}/kernel/{{mesh}}_{{kind}}_y{{y}}_s{{scale}}.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/kernel.py"


rule figure1:
    """B_t at six scales up to t_max on one shape."""
    input:
        mesh=f"{WORK}/meshes/{FIG1['mesh']}.npz",
        kernels=FIG1_KERNELS,
    output:
        figure=report(f"{FIGURES}/figure1.png", caption="../report/figure1.rst", category="Kernels",
                      subcategory="Support (C1, C4)"),
        csv=f"{RESULTS}/figure1_supports.csv",
    params:
        code=CODE["experiments/figure1.py"],
        size=config["render"]["size"],
    threads: 1
    resources:
        mem_mb=2000,
        runtime=15,
    log:
        f"{LOGS}/figure1.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/figure1.py"


rule figure2:
    """P_t and B_t in 1D at t and 2t; the stretching claim C10."""
    output:
        figure=report(f"{FIGURES}/figure2.png", caption="../report/figure2.rst", category="Kernels",
                      subcategory="1D stretching (C10)"),
        csv=f"{RESULTS}/figure2_1d.csv",
        md=f"{RESULTS}/figure2_1d.md",
    params:
        code=CODE["experiments/figure2.py"],
        cfg=config["figure2"],
    threads: 1
    resources:
        mem_mb=2000,
        runtime=15,
    log:
        f"{LOGS}/figure2.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/figure2.py"


rule figure4:
    """P_t and B_t on one model at several scales (the paper's Figure 4: one image per model, so
    that each fits a screen)."""
    input:
        mesh=f"{WORK}/meshes/{{mesh}}.npz",
        kernels=lambda w: [kernel_file(w.mesh, kind, s) for kind in ("prebiharmonic", "biharmonic")
                           for s in FIG4["scales"]],
    output:
        report(f"{FIGURES}/figure4_{{mesh}}.png", caption="../report/figure4.rst", category="Kernels",
               subcategory="Figure 4 (C1, C2)"),
    wildcard_constraints:
        mesh="|".join(FIG4["meshes"]),
    params:
        code=CODE["experiments/figure4.py"],
        size=config["render"]["size"],
        scales=FIG4["scales"],
    threads: 1
    resources:
        mem_mb=2000,
        runtime=15,
    log:
        f"{LOGS}/figure4/{{mesh}}.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/figure4.py"


rule limits:
    """C3, C4: the QP at and just above t_max against 1 and G(., y) / G(y, y)."""
    input:
        [f"{WORK}/meshes/{m}.npz" for m in config["limits"]["meshes"]],
    output:
        csv=f"{RESULTS}/limits.csv",
        md=f"{RESULTS}/limits.md",
    params:
        code=CODE["experiments/limits.py"],
        cfg=config["limits"],
        centres=CENTRES,
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    benchmark:
        f"{WORK}/benchmarks/limits.tsv",
    log:
        f"{LOGS}/limits.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/limits.py"


rule solver_agreement:
    """C7, C9: every solver on the same kernels, and the exact against the nonneg form of P_t."""
    input:
        f"{WORK}/meshes/{config['solver_agreement']['mesh']}.npz",
    output:
        csv=f"{RESULTS}/solver_agreement.csv",
        md=f"{RESULTS}/solver_agreement.md",
    params:
        code=CODE["experiments/solver_agreement.py"],
        cfg=config["solver_agreement"],
        centres=CENTRES,
    threads: 1
    resources:
        mem_mb=2000,
        runtime=60,
    benchmark:
        f"{WORK}/benchmarks/solver_agreement.tsv",
    log:
        f"{LOGS}/solver_agreement.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/solver_agreement.py"


rule support_growth:
    """C1, C2: supports on a fine geometric grid of scales; growth through two-rings."""
    input:
        f"{WORK}/meshes/{config['support_growth']['mesh']}.npz",
    output:
        csv=f"{RESULTS}/support_growth.csv",
    params:
        code=CODE["experiments/support_growth.py"],
        cfg=config["support_growth"],
        centres=CENTRES,
        solver=config["solver"],
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    benchmark:
        f"{WORK}/benchmarks/support_growth.tsv",
    log:
        f"{LOGS}/support_growth.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/support_growth.py"


# Applications (Section 7): RBF interpolation (Figure 7, C13); correspondence by multiscale
# descriptors, separation of points (Figures 8, 9, C14).

include: "applications_shards.smk"


PRODUCTS += [
    f"{RESULTS}/interpolation.csv",
    f"{RESULTS}/interpolation.md",
    f"{FIGURES}/figure7.png",
    f"{RESULTS}/correspondence_meshes.csv",
    f"{RESULTS}/correspondence_meshes.md",
    f"{RESULTS}/correspondence.csv",
    f"{RESULTS}/correspondence_curves.csv",
    f"{RESULTS}/correspondence_summary.csv",
    f"{RESULTS}/correspondence_summary.md",
    f"{FIGURES}/correspondence_curves.png",
    f"{RESULTS}/separation.csv",
    f"{RESULTS}/separation.md",
    f"{FIGURES}/figure8.png",
    f"{FIGURES}/figure9.png",
]


rule interpolation:
    """C13: anchors reproduced, error against z on a sphere as m grows, conditioning; Figure 7."""
    input:
        human=human_input(APP["interpolation"]["figure"]["mesh"].startswith("human")),
    output:
        csv=f"{RESULTS}/interpolation.csv",
        md=f"{RESULTS}/interpolation.md",
        figure=report(f"{FIGURES}/figure7.png", caption="../report/figure7.rst",
                      category="Applications", subcategory="Interpolation (C13)"),
    params:
        code=CODE["experiments/interpolation.py"],
        cfg=APP["interpolation"],
        seed=APP["seed"],
        size=config["render"]["size"],
        laplacian=config["laplacian"],
    threads: 2
    resources:
        mem_mb=2000,
        runtime=30,
    benchmark:
        f"{WORK}/benchmarks/interpolation.tsv",
    log:
        f"{LOGS}/interpolation.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/interpolation.py"


rule app_meshes:
    """The correspondence pairs (human rest/poses, a shape and its bent copy) and landmarks."""
    input:
        human=human_input(bool(APP_CORR["poses"]) or APP_SECOND.startswith("human")),
    output:
        meshes=[app_mesh(s) for s in APP_SHAPES],
        landmarks=f"{APP_DIR}/landmarks.json",
        csv=f"{RESULTS}/correspondence_meshes.csv",
        md=f"{RESULTS}/correspondence_meshes.md",
    params:
        code=CODE["experiments/app_meshes.py"],
        cfg=APP_CORR | {"seed": APP["seed"]},
        names=APP_SHAPES,
        pairs=[(s, t) for _, s, t in APP_PAIRS],
        laplacian=config["laplacian"],
    threads: 1
    resources:
        mem_mb=2000,
        runtime=15,
    benchmark:
        f"{WORK}/benchmarks/app_meshes.tsv",
    log:
        f"{LOGS}/app_meshes.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/app_meshes.py"


rule app_descriptors:
    """One shape's descriptors of one kind at its pair's landmarks (one job per shard)."""
    input:
        mesh=lambda w: app_mesh(w.shape),
        landmarks=f"{APP_DIR}/landmarks.json",
    output:
        f"{APP_DIR}/descriptors/{{shape}}_{{descriptor}}.npz",
    wildcard_constraints:
        shape="|".join(APP_SHAPES),
        descriptor="|".join(APP_KINDS),
    params:
        code=CODE["experiments/app_descriptors.py"],
        source=lambda w: APP_SOURCE[w.shape],
        n_scales=APP_CORR["n_scales"],
        solver=config["solver"],
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    benchmark:
        f"{WORK}/benchmarks/app_descriptors/{{shape}}_{{descriptor}}.tsv",
    log:
        f"{LOGS}/app_descriptors/{{shape}}_{{descriptor}}.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/app_descriptors.py"


rule app_correspondence:
    """C14: maps on every pair with 2, 3, 5 landmarks; Princeton-protocol geodesic errors."""
    input:
        meshes=[app_mesh(s) for s in APP_SHAPES],
        descriptors=[app_descriptors(s, k) for s, k in APP_KEYS],
    output:
        csv=f"{RESULTS}/correspondence.csv",
        curves=f"{RESULTS}/correspondence_curves.csv",
        summary=f"{RESULTS}/correspondence_summary.csv",
        md=f"{RESULTS}/correspondence_summary.md",
        figure=report(f"{FIGURES}/correspondence_curves.png",
                      caption="../report/correspondence_curves.rst", category="Applications",
                      subcategory="Descriptors (C14)"),
    params:
        code=CODE["experiments/app_correspondence.py"],
        names=APP_SHAPES,
        descriptor_keys=APP_KEYS,
        pairs=APP_PAIRS,
        kinds=APP_KINDS,
        landmarks=APP_CORR["landmarks"],
        sample=APP_CORR["sample"],
        seed=APP["seed"],
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    benchmark:
        f"{WORK}/benchmarks/app_correspondence.tsv",
    log:
        f"{LOGS}/app_correspondence.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/app_correspondence.py"


rule figure8:
    """C14: separation of points by the curves of one landmark, B against heat (and G)."""
    input:
        mesh=app_mesh(APP["separation"]["shape"]),
        landmarks=f"{APP_DIR}/landmarks.json",
        descriptors=[app_descriptors(APP["separation"]["shape"], k) for k in APP_KINDS],
    output:
        csv=f"{RESULTS}/separation.csv",
        md=f"{RESULTS}/separation.md",
        figure=report(f"{FIGURES}/figure8.png", caption="../report/figure8.rst",
                      category="Applications", subcategory="Descriptors (C14)"),
    params:
        code=CODE["experiments/figure8.py"],
        shape=APP["separation"]["shape"],
        kinds=APP_KINDS,
        points=APP["separation"]["points"],
        close=APP["separation"]["close"],
        seed=APP["seed"],
        size=config["render"]["size"],
    threads: 1
    resources:
        mem_mb=2000,
        runtime=15,
    log:
        f"{LOGS}/figure8.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/figure8.py"


rule figure9:
    """Dense maps from two landmarks, drawn through a smooth function (Figure 9)."""
    input:
        meshes=[app_mesh(s) for s in APP_SHAPES],
        landmarks=f"{APP_DIR}/landmarks.json",
        descriptors=[app_descriptors(s, k) for s, k in APP_KEYS],
    output:
        report(f"{FIGURES}/figure9.png", caption="../report/figure9.rst", category="Applications",
                  subcategory="Descriptors (C14)"),
    params:
        code=CODE["experiments/figure9.py"],
        names=APP_SHAPES,
        descriptor_keys=APP_KEYS,
        pairs=[(s, t) for _, s, t in APP_PAIRS if t in (f"human-pose-{APP['figure9_pose']}",
                                                     f"{APP_SECOND}-bent")],
        kinds=APP_KINDS,
        landmarks=min(APP_CORR["landmarks"]),
        size=config["render"]["size"],
    threads: 1
    resources:
        mem_mb=2000,
        runtime=15,
    log:
        f"{LOGS}/figure9.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/figure9.py"

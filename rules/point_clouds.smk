# Point clouds (issue 19): kernels on clouds of a mesh's vertices and of points sampled on its
# surface, against the mesh's kernels (and noise on the points); a cloud cut by a plane against
# the whole cloud (a partial scan without a mesh).

CLOUDS = config["point_clouds"]

PRODUCTS += [
    f"{RESULTS}/point_clouds.csv",
    f"{RESULTS}/point_clouds.md",
    f"{RESULTS}/point_clouds_noise.csv",
    f"{RESULTS}/point_clouds_noise.md",
    f"{FIGURES}/point_clouds.png",
    f"{RESULTS}/point_clouds_partial.csv",
    f"{RESULTS}/point_clouds_partial.md",
]


rule point_clouds:
    """P_t, B_t and heat on clouds of several densities against the mesh's, carried to the points;
    noise on a cloud's points against the clean cloud."""
    input:
        human=human_input(any(e["mesh"].startswith("human") for e in [*CLOUDS["meshes"], CLOUDS["noise"]])),
    output:
        csv=f"{RESULTS}/point_clouds.csv",
        md=f"{RESULTS}/point_clouds.md",
        noise_csv=f"{RESULTS}/point_clouds_noise.csv",
        noise_md=f"{RESULTS}/point_clouds_noise.md",
        figure=report(f"{FIGURES}/point_clouds.png", caption="../report/point_clouds.rst",
                      category="Point clouds"),
    params:
        code=CODE["experiments/point_clouds.py"],
        cfg=CLOUDS,
        solver=config["solver"],
        size=config["render"]["size"],
    threads: 1
    resources:
        mem_mb=4000,
        runtime=60,
    benchmark:
        f"{WORK}/benchmarks/point_clouds.tsv",
    log:
        f"{LOGS}/point_clouds.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/point_clouds.py"


rule point_clouds_partial:
    """A sampled cloud cut by a plane: the part's kernels against the whole cloud's on the kept points."""
    input:
        human=human_input(any(c["mesh"].startswith("human") for c in CLOUDS["partial"]["cuts"])),
    output:
        csv=f"{RESULTS}/point_clouds_partial.csv",
        md=f"{RESULTS}/point_clouds_partial.md",
    params:
        code=CODE["experiments/point_clouds_partial.py"],
        cfg=CLOUDS["partial"] | {key: CLOUDS[key] for key in ("n_neighbors", "seed")},
        solver=config["solver"],
    threads: 1
    resources:
        mem_mb=4000,
        runtime=30,
    benchmark:
        f"{WORK}/benchmarks/point_clouds_partial.tsv",
    log:
        f"{LOGS}/point_clouds_partial.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/point_clouds_partial.py"

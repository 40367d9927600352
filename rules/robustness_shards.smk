# The variant jobs (shards) of rules/robustness.smk, from the config: functions only (included by it).

from msk.certificate import SUPPORT_TOL

ROB = config["robustness"]
# a kernel carried from a remeshed variant is interpolated across its support border: a looser support
INTERPOLATED_SUPPORT_TOL = 1e-3
EXPERIMENTS = ["noise", "tessellation", "deformation", "partial"]


def _robustness_shards():
    """Every variant job: (experiment, name) -> what to build, the original and how to compare."""
    shards = {}
    noise = ROB["noise"]
    for direction in noise["directions"]:
        for sigma in noise["sigmas"]:
            shards["noise", f"{direction}-{sigma:g}"] = {
                "variant": {"type": "noise", "sigma": sigma, "direction": direction, "seed": noise["seed"]},
                "mesh": noise["mesh"], "y": noise["y"], "scales": noise["scales"],
                "same": "scale", "on": "original", "by": "vertex map", "support_tol": SUPPORT_TOL}
    tess = ROB["tessellation"]
    for n in tess["sizes"]:
        shards["tessellation", str(n)] = {
            "variant": {"type": "decimate", "n_vertices": n, "seed": tess["seed"]},
            "mesh": tess["mesh"], "y": tess["y"], "scales": tess["scales"],
            "same": "scale", "on": "variant", "by": "closest point", "support_tol": INTERPOLATED_SUPPORT_TOL}
    deform = ROB["deformation"]
    # near-isometries keep the area, and the kernels are local: compare at the same budget t (a
    # global t_max, B's above all, moves with the whole shape); scaling keeps t / t_max instead
    same_connectivity = {"scales": deform["scales"], "same": "t", "on": "original",
                         "by": "vertex map", "support_tol": SUPPORT_TOL}
    for pose in deform["poses"]["poses"]:
        shards["deformation", f"pose-{pose}"] = {"variant": {"type": "pose", "pose": pose},
                                                  "mesh": "human", "y": deform["poses"]["y"],
                                                  **same_connectivity}
    bend = deform["bend"]
    shards["deformation", "bent"] = {"variant": {"type": "bend", "angle_deg": bend["angle_deg"]},
                                     "mesh": bend["mesh"], "y": bend["y"], **same_connectivity}
    controls = deform["controls"]
    shards["deformation", "rigid"] = {"variant": {"type": "rigid", "seed": controls["seed"]},
                                      "mesh": controls["mesh"], "y": controls["y"], **same_connectivity}
    shards["deformation", "scaled"] = {"variant": {"type": "scale", "factor": controls["factor"]},
                                       "mesh": controls["mesh"], "y": controls["y"],
                                       **same_connectivity, "same": "scale"}
    partial = ROB["partial"]
    sub = partial["submesh"]
    shards["partial", "submesh"] = {"variant": {"type": "submesh", "around": sub["around"], "rings": 2},
                                    "mesh": sub["mesh"], "y": sub["y"],
                                    "scales": sorted(set(partial["scales"]) | {sub["around"]}),
                                    "same": "t", "on": "variant", "by": "vertex map", "support_tol": SUPPORT_TOL}
    for cut in partial["cuts"]:
        shards["partial", cut["name"]] = {
            "variant": {"type": "cut", "normal": cut["normal"], "offset": cut["offset"], "keep": cut["keep"]},
            "mesh": cut["mesh"], "y": cut["y"], "scales": partial["scales"],
            "same": "t", "on": "variant", "by": "closest point", "support_tol": INTERPOLATED_SUPPORT_TOL}
    return shards


SHARDS = _robustness_shards()


def _shard_files(experiment, ext):
    return [f"{WORK}/robustness/{e}/{v}.{ext}" for e, v in SHARDS if e == experiment]


def _references(shard):
    return [kernel_file(shard["mesh"], kind, s, shard["y"])
            for kind in ("prebiharmonic", "biharmonic") for s in shard["scales"]]

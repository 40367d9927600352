"""Rule app_meshes: the shape pairs of the correspondence experiment, and their landmarks.

Pairs (source, target) share their connectivity, so the true map is the vertex identity:
- the human at rest and each of its poses, optionally remeshed isotropically (pymeshlab) to a
  target edge length; the poses' vertices are then placed at the same barycentric positions in
  the posed triangles (``msk.transfer.transfer`` of the posed coordinates);
- a second shape and a copy bent near-isometrically (``msk.variants.bent``).
Landmarks: farthest point sampling on each source (``msk.farthest_points``, seeded), the same
vertex ids on the target; the first k of them are the k-landmark set (nested sets).
"""

import numpy as np
import pandas as pd

import msk
from msk import variants
from msk.mesh import Mesh
from msk.repro.workflow import save_mesh, start_log, write_json, write_table
from msk.transfer import transfer

log = start_log(snakemake)  # noqa: F821
cfg = snakemake.params.cfg  # noqa: F821
out = dict(zip(snakemake.params.names, snakemake.output.meshes, strict=True))  # noqa: F821

rows, landmarks, meshes = [], {}, {}
if cfg["poses"]:
    rest = msk.load_mesh("human")
    source = rest
    if cfg["human_edge"] is not None:   # an edge length in units of sqrt(area)
        source = variants.remeshed(rest, target_edge=cfg["human_edge"] * np.sqrt(rest.area)).mesh
    meshes["human"] = source
for k in cfg["poses"]:
    posed = msk.load_mesh(f"human-pose-{k}")
    V = posed.V if source is rest else transfer(posed.V, rest, source)
    meshes[f"human-pose-{k}"] = Mesh(V, source.F, name=f"{source.name}-pose-{k}")
second = cfg["second"]
shape = msk.load_mesh(second["mesh"])
meshes[second["mesh"]] = shape
bent = variants.bent(shape, angle_deg=second["angle_deg"])
log.info("%s", bent.description)
meshes[f"{second['mesh']}-bent"] = bent.mesh
pairs = snakemake.params.pairs  # noqa: F821
for s, t in pairs:
    landmarks[s] = msk.farthest_points(meshes[s], max(cfg["landmarks"]), seed=cfg["seed"]).tolist()
    d = variants.edge_distortion(meshes[s], meshes[t].V)
    rows.append({"source": s, "target": t, "vertices": meshes[t].n_vertices,
                 "faces": meshes[t].n_faces, "source_area": meshes[s].area,
                 "target_area": meshes[t].area, "edge_change_median": d["median"],
                 "edge_change_p95": d["p95"], "edge_change_max": d["max"],
                 "landmarks": " ".join(map(str, landmarks[s]))})
    log.info("%s", rows[-1])
for name, path in out.items():
    save_mesh(path, meshes[name])
write_json(snakemake.output.landmarks, {"seed": cfg["seed"], "method": "farthest point sampling "  # noqa: F821
            "(Dijkstra along edges), first vertex drawn by numpy default_rng(seed)",
            "landmarks": landmarks})
write_table(pd.DataFrame(rows), snakemake.output.csv, snakemake.output.md)  # noqa: F821

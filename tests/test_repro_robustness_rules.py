"""The robustness rules' steps (msk.repro.robustness: make_variant, variant_table, gathered) against
hand-derived values: scaling by 2 multiplies the area by 4; a rigid motion leaves every edge and the
kernel unchanged; the part around a support covers it; the tables sort as documented."""

import numpy as np
import pandas as pd
import pytest

import msk
from msk.certificate import SUPPORT_TOL
from msk.kernel import kernel
from msk.repro.robustness import MEASURES, gathered, make_variant, support_outside, variant_table

Y = 60


@pytest.fixture(scope="module")
def patch():
    return msk.patch(n=11)


@pytest.fixture(scope="module")
def references(patch):
    out = []
    # B_t's t_min is 2 vertex areas, 0.077 t_max on this grid
    for kind, scale in (("prebiharmonic", 0.05), ("biharmonic", 0.3)):
        k = kernel(patch, Y, kind, scale=scale)
        out.append((k.values, {"kind": kind, "scale": k.scale, "t": k.t}))
    return out


def test_make_variant_scale_rigid_and_unknown(patch, references):
    scaled = make_variant(patch, {"type": "scale", "factor": 2.0}, references)
    assert scaled.mesh.area == pytest.approx(4 * patch.area)
    assert scaled.mesh.n_vertices == patch.n_vertices
    rigid = make_variant(patch, {"type": "rigid", "seed": 3}, references)
    E = patch.edges
    lengths = [np.linalg.norm(m.V[E[:, 0]] - m.V[E[:, 1]], axis=1) for m in (patch, rigid.mesh)]
    assert np.allclose(*lengths, atol=1e-12)
    with pytest.raises(ValueError, match="unknown variant type"):
        make_variant(patch, {"type": "melt"}, references)


def test_make_variant_submesh_covers_the_support(patch, references):
    part = make_variant(patch, {"type": "submesh", "around": 0.05, "rings": 2}, references)
    assert part.mesh.n_vertices < patch.n_vertices
    values = references[0][0]                               # P_t at scale 0.05
    assert part.mesh.n_vertices >= (np.abs(values) > SUPPORT_TOL).sum()
    assert support_outside(patch, values, part.mesh) == 0.0


def test_variant_table_of_a_rigid_motion(patch, references):
    variant = make_variant(patch, {"type": "rigid", "seed": 1}, references)
    shard = {"y": Y, "same": "scale", "on": "original", "by": "vertex map",
             "support_tol": SUPPORT_TOL, "variant": {"type": "rigid", "seed": 1}}
    table, family = variant_table(patch, references, variant, shard, "rigid", "deformation")
    assert list(table.columns[:3]) == ["variant", "mesh", "description"]
    assert (table.variant == "rigid").all() and (table["same"] == "t / t_max").all()
    assert len(table) == len(references) == len(family)
    assert (table.max_abs <= 1e-8).all() and (table.iou == 1.0).all()
    assert "support_outside_part" not in table and "sigma" not in table


def test_variant_table_of_a_part_around_a_support(patch, references):
    spec = {"type": "submesh", "around": 0.05, "rings": 2}
    variant = make_variant(patch, spec, references)
    shard = {"y": Y, "same": "t", "on": "original", "by": "vertex map",
             "support_tol": SUPPORT_TOL, "variant": spec}
    table = variant_table(patch, references, variant, shard, "submesh", "partial")[0]
    assert (table["same"] == "t").all()
    p = table[table.kind == "prebiharmonic"].iloc[0]
    # the part holds P_t's support and its 2-ring: nothing outside, and the same kernel (C5)
    assert p.support_outside_part == 0.0 and p.max_abs <= 1e-6
    assert p.variant_t == pytest.approx(p.t)


def test_gathered_sorts_vertex_counts_descending():
    def shard(n):
        return pd.DataFrame({"variant": [str(n)] * 2, "kind": ["prebiharmonic", "biharmonic"],
                             "scale": [0.1, 0.1], "variant_n_vertices": [n, n],
                             "centre_offset": [0.0, 0.0], "transfer": ["x", "x"], "same": ["t", "t"],
                             **{m: [0.0, 0.0] for m in MEASURES[:5]}})
    table, markdown = gathered([shard(500), shard(2000), shard(1000)], "tessellation")
    assert list(table.variant_n_vertices) == [2000, 2000, 1000, 1000, 500, 500]
    assert list(table.kind[:2]) == ["biharmonic", "prebiharmonic"]
    assert list(markdown.columns) == ["variant_n_vertices", "centre_offset", "kind", "scale",
                                      *MEASURES]

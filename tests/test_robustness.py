"""The robustness step (msk.repro.robustness) against theorems and hand counts:
a kernel is invariant to rigid motions and, at the same t / t_max, to uniform scaling, with t
scaling as an area (C6); on the vertex-sharing part around its support it is the whole-mesh kernel
at the same t (C5); the uncovered support fraction of a grid is a count of its columns."""

import numpy as np
import pytest

import msk
from msk import variants as mv
from msk.kernel import kernel
from msk.repro import robustness
from msk.repro.robustness import load_family, save_family, support_outside, variant_family
from msk.transfer import closest_points


@pytest.fixture(scope="module")
def patch():
    return msk.patch()


def _references(mesh, y, scales):
    refs = []
    for kind in ("prebiharmonic", "biharmonic"):
        for s in scales:
            k = kernel(mesh, y, kind, scale=s)
            refs.append((k.values, {"kind": kind, "scale": k.scale, "t": k.t}))
    return refs


def test_rigid_motion_and_scaling_leave_the_kernel_unchanged(patch):
    refs = _references(patch, 840, [0.02, 0.08])
    for variant, area_ratio in [(mv.rigid(patch, seed=1), 1.0), (mv.scaled(patch, 3.0), 9.0)]:
        rows, family = variant_family(patch, refs, variant, 840)
        for row, k, (f, _) in zip(rows, family, refs):
            assert row["max_abs"] <= 1e-8 and row["iou"] == 1.0
            assert row["transfer"] == "variant -> original by vertex map"
            # t / t_max is kept; t is an area, so it scales by factor^2
            assert abs(row["variant_t"] / row["t"] / area_ratio - 1) < 1e-9
            other = robustness.compare_variant(patch, f, variant, k.values, on="variant")
            assert other["max_abs"] <= 1e-8 and other["transfer"] == "original -> variant by vertex map"
    with pytest.raises(ValueError, match="same"):
        variant_family(patch, refs, mv.rigid(patch, seed=1), 840, same="area")


def test_same_budget_on_the_exact_part_gives_the_whole_kernel(patch):
    refs = _references(patch, 840, [0.01])
    support = np.any([np.abs(v) > 1e-7 for v, _ in refs], axis=0)
    part = mv.submesh_around(patch, support, 2)
    assert part.mesh.n_vertices < patch.n_vertices / 2
    rows, family = variant_family(patch, refs, part, 840, same="t", on="variant")
    for row, k in zip(rows, family):
        assert abs(k.t - row["t"]) <= 1e-12 * row["t"]       # same budget t, another t_max
        assert row["max_abs"] <= 1e-6
        assert support_outside(patch, refs[0][0], part.mesh) == 0.0


def test_support_outside_counts_the_uncovered_columns(patch):
    x = patch.V[:, 0]
    values = (x < 0.3).astype(float)               # support: columns x = 0 .. 0.275 (step 0.025)
    part = mv.plane_cut(patch, [1, 0, 0], 0.2, keep="negative").mesh
    # uncovered: the columns 0.225, 0.25, 0.275, a grid step (more than half an edge) from x <= 0.2
    w = patch.vertex_areas
    expected = w[(x > 0.21) & (x < 0.3)].sum() / w[x < 0.3].sum()
    assert abs(support_outside(patch, values, part) - expected) < 1e-12
    assert support_outside(patch, values, mv.plane_cut(patch, [1, 0, 0], 0.5, keep="negative").mesh) == 0


def test_compare_variant_by_closest_point_on_a_decimation():
    cow = msk.load_mesh("cow")
    coarse = mv.decimated(cow, 1000)
    f = cow.V @ np.array([0.3, -1.0, 0.5])
    got = robustness.compare_variant(cow, f, coarse, coarse.mesh.V @ np.array([0.3, -1.0, 0.5]), on="variant",
                             by="closest point")
    # a linear function carried by closest point differs by at most |a| times the surface distance
    distance = closest_points(cow, coarse.mesh.V)[2].max()
    assert got["max_abs"] <= np.linalg.norm([0.3, -1.0, 0.5]) * distance + 1e-12
    assert got["transfer"] == "original -> variant by closest point"
    with pytest.raises(ValueError, match="on must be"):
        robustness.compare_variant(cow, f, coarse, f, on="both")


def test_family_file_round_trip(tmp_path, patch):
    ks = [kernel(patch, 840, "biharmonic", scale=0.05), kernel(patch, 840, "prebiharmonic", t=0.02)]
    save_family(tmp_path / "f.npz", patch, ks, [0.05, 0.3])
    mesh, family = load_family(tmp_path / "f.npz")
    assert np.array_equal(mesh.F, patch.F)
    assert [(k["kind"], k["reference_scale"], k["y"]) for k in family] == [
        ("biharmonic", 0.05, 840), ("prebiharmonic", 0.3, 840)]
    assert np.array_equal(family[1]["values"], ks[1].values) and family[1]["t"] == 0.02

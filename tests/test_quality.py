"""Mesh quality against hand counts on a uniform grid, eigenvalue bounds, and planted defects."""

import numpy as np
import pytest
import scipy.linalg

import msk
from msk.cli import main
from msk.quality import STIFFNESS_LIMIT, TINY_AREA


def needle(mesh: msk.Mesh, i: int, gap: float = 1e-9) -> msk.Mesh:
    """``mesh`` with vertex ``i`` moved to within ``gap`` of its first neighbour."""
    V = np.array(mesh.V)
    j = int(mesh.adjacency[i].indices[0])
    V[i] = V[j] + gap * (V[i] - V[j]) / np.linalg.norm(V[i] - V[j])
    return msk.Mesh(V, mesh.F, name=f"{mesh.name}-needle")


@pytest.mark.parametrize("n, size", [(11, 1.0), (41, 1.0), (11, 7.0)])
def test_uniform_grid_by_hand(n, size):
    # Right isosceles triangles of legs h: an axis edge faces two 45-degree corners (weight
    # (1 + 1) / 2 = 1, a half on the boundary), a diagonal two right angles (weight 0); so
    # L_ii = 4 inside, 2 on a side, 1 at a corner. Voronoi areas: h^2, h^2/2, h^2/4. Hence every
    # (W^-1 L)_ii is 4 / h^2 and the stiffness is 4 / h^2 * size^2 = 4 (n - 1)^2 at any size.
    q = msk.patch(n, size).quality
    assert q.stiffness == pytest.approx(4 * (n - 1) ** 2, rel=1e-12)
    assert q.smallest_angle == pytest.approx(45.0, abs=1e-12)
    assert (q.needles, q.caps, q.tiny_areas) == (0, 0, 0)
    # the smallest area (a corner, h^2/4) over the mean (size^2 / n^2)
    assert q.smallest_area_ratio == pytest.approx(n**2 / (4 * (n - 1) ** 2), rel=1e-12)
    assert not q.ill_conditioned and q.advice.startswith("well-conditioned")


def test_stiffness_brackets_the_largest_eigenvalue():
    # e_i^T L e_i / e_i^T W e_i = L_ii / w_i <= lambda_max(W^-1 L) <= 2 max_i L_ii / w_i (Gershgorin,
    # rows of L sum to zero), all times the area
    mesh = msk.load_mesh("bone")
    top = scipy.linalg.eigh(mesh.laplacian.toarray(), np.diag(mesh.vertex_areas), eigvals_only=True,
                            subset_by_index=[mesh.n_vertices - 1, mesh.n_vertices - 1])[0]
    assert mesh.quality.stiffness <= top * mesh.area * (1 + 1e-9) <= 2 * mesh.quality.stiffness


def test_the_clean_data_sets_are_below_the_limit():
    for name in ["cow", "bunny", "bone", "sphere", "patch", "human"]:
        q = msk.load_mesh(name).quality
        assert q.stiffness < STIFFNESS_LIMIT / 2, name


def test_a_vertex_next_to_a_neighbour_makes_needles_and_is_ill_conditioned():
    q = needle(msk.patch(11), 60).quality
    assert q.needles >= 1 and q.smallest_angle < 1e-5
    assert q.stiffness > STIFFNESS_LIMIT and q.ill_conditioned
    assert 'laplacian="intrinsic-delaunay"' in q.advice and "remeshed" in q.advice
    assert q.tiny_areas == 0      # its faces are thin, but each vertex keeps a normal area
    # the intrinsic Delaunay Laplacian mollifies the 1e-9 edge to about 1e-5 mean edges: stiffer
    # than the grid still, but by orders of magnitude less; when it is still above the limit, the
    # advice does not suggest it again
    fixed = needle(msk.patch(11), 60).with_laplacian("intrinsic-delaunay").quality
    assert fixed.stiffness < q.stiffness / 100
    q = needle(msk.patch(41), 840).with_laplacian("intrinsic-delaunay").quality
    assert q.ill_conditioned and "intrinsic-delaunay" not in q.advice and "remeshed" in q.advice


def test_a_shrunk_one_ring_gives_a_tiny_area_and_caps():
    mesh = msk.patch(11)
    ring = mesh.ring([60])
    V = np.array(mesh.V)
    V[ring] = V[60] + 1e-3 * (V[ring] - V[60])      # vertex 60's faces shrink by 1e-6 in area
    q = msk.Mesh(V, mesh.F).quality
    assert q.tiny_areas >= 1 and q.smallest_area_ratio < TINY_AREA
    assert q.caps + q.needles >= 8                    # the faces between the ring and the next one
    assert q.ill_conditioned


def test_msk_info_prints_the_quality_and_the_advice(tmp_path, capsys):
    assert main(["info", "patch"]) == 0
    out = capsys.readouterr().out
    assert "stiffness: 6400" in out and "smallest_angle: 45" in out and "advice" not in out
    mesh = needle(msk.patch(11), 60)
    path = tmp_path / "needle.obj"        # OBJ in full precision: PLY's float32 would close the gap
    path.write_text("".join(f"v {x!r} {y!r} {z!r}\n" for x, y, z in mesh.V.tolist())
                    + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in mesh.F.tolist()))
    assert main(["info", str(path)]) == 0
    out = capsys.readouterr().out
    advice = next(line for line in out.splitlines() if line.strip().startswith("advice:"))
    assert "ill-conditioned" in advice and "intrinsic-delaunay" in advice
    assert main(["info", str(tmp_path / "missing.ply"), "--laplacian", "intrinsic-delaunay"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("msk info: error:")

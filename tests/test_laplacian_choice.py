"""The intrinsic Delaunay Laplacian (robust-laplacian) against theorems, and its plumbing."""

import numpy as np
import pytest
import robust_laplacian
import scipy.sparse as sp

import msk
from msk import variants
from msk.cli import main
from msk.repro.workflow import load_saved_mesh, save_mesh

IDT = "intrinsic-delaunay"


def needle(mesh: msk.Mesh, i: int, gap: float = 1e-9) -> msk.Mesh:
    """``mesh`` with vertex ``i`` moved to within ``gap`` of its first neighbour."""
    V = np.array(mesh.V)
    j = int(mesh.adjacency[i].indices[0])
    V[i] = V[j] + gap * (V[i] - V[j]) / np.linalg.norm(V[i] - V[j])
    return msk.Mesh(V, mesh.F, name=f"{mesh.name}-needle")


def negative_weights(L) -> int:
    """Edges whose cotan weight -L_ij is negative."""
    off = sp.triu(L, k=1).tocoo()
    return int((off.data > 1e-12).sum())


@pytest.mark.parametrize("mesh", [msk.patch(11), msk.sphere()], ids=["patch", "sphere"])
def test_on_a_delaunay_mesh_nothing_flips(mesh):
    # an already (intrinsically) Delaunay mesh needs no flip: the same cotan weights. The masses
    # differ (lumped barycentric: a third of the incident faces' areas, not mixed Voronoi)
    other = mesh.with_laplacian(IDT)
    assert abs(other.laplacian - mesh.laplacian).max() < 1e-12
    third = np.zeros(mesh.n_vertices)
    np.add.at(third, mesh.F.ravel(), np.repeat(mesh.face_areas / 3, 3))
    np.testing.assert_allclose(other.vertex_areas, third, rtol=1e-12)
    assert other.vertex_areas.sum() == pytest.approx(mesh.area, rel=1e-13)


def test_on_a_sliver_mesh_no_weight_is_negative_and_the_kernel_certifies():
    mesh = needle(msk.patch(41), 840)
    fixed = mesh.with_laplacian(IDT)
    assert negative_weights(mesh.laplacian) > 0 and negative_weights(fixed.laplacian) == 0
    for L in (mesh.laplacian, fixed.laplacian):   # both symmetric, rows summing to zero
        assert abs(L - L.T).max() == 0 and abs(L.sum(axis=1)).max() < 1e-8 * abs(L).max()
    # the masses sum to the surface area (mollification added under 1e-4 relative before rescaling)
    raw = robust_laplacian.mesh_laplacian(np.array(mesh.V), np.array(mesh.F))[1].diagonal().sum()
    assert 0 < raw / mesh.area - 1 < 1e-4
    assert fixed.vertex_areas.sum() == pytest.approx(mesh.area, rel=1e-13)
    assert fixed.area == mesh.area
    P = msk.prebiharmonic_kernel(fixed, 840, scale=0.05)
    assert P.certificate.passed
    assert fixed.vertex_areas @ np.abs(P.values) == pytest.approx(0.05 * fixed.area, rel=1e-4)


def test_the_kind_travels_with_the_mesh(tmp_path):
    mesh = msk.load_mesh("cow", laplacian=IDT)
    assert mesh.laplacian_kind == IDT and IDT in repr(mesh)
    cotan = mesh.with_laplacian("cotan")
    assert cotan.laplacian_kind == "cotan" and mesh.laplacian_kind == IDT
    assert np.array_equal(cotan.V, mesh.V) and np.array_equal(cotan.F, mesh.F)
    assert cotan.name == mesh.name and "laplacian" not in repr(cotan)
    assert mesh.submesh(np.arange(100))[0].laplacian_kind == IDT
    assert variants.decimated(mesh, 1000, seed=0).mesh.laplacian_kind == IDT
    save_mesh(tmp_path / "m.npz", mesh)
    back = load_saved_mesh(tmp_path / "m.npz")
    assert back.laplacian_kind == IDT and abs(back.laplacian - mesh.laplacian).max() == 0
    np.savez(tmp_path / "old.npz", V=mesh.V, F=mesh.F, name=mesh.name)   # written before the kind
    assert load_saved_mesh(tmp_path / "old.npz").laplacian_kind == "cotan"
    with pytest.raises(ValueError, match="unknown laplacian 'voronoi'"):
        msk.Mesh(mesh.V, mesh.F, laplacian="voronoi")


def test_the_cli_takes_the_laplacian(tmp_path, capsys):
    # B_t's t_max depends on the vertex areas (the same L on this Delaunay grid, other masses)
    mesh = msk.load_mesh("patch")
    printed = {}
    for kind in ("cotan", IDT):
        assert main(["tmax", "patch", "-y", "840", "--kind", "biharmonic", "--laplacian", kind]) == 0
        printed[kind] = float(capsys.readouterr().out)
        assert printed[kind] == pytest.approx(msk.tmax(mesh.with_laplacian(kind), 840, "biharmonic"),
                                              rel=1e-11)
    assert abs(printed[IDT] / printed["cotan"] - 1) > 1e-3
    out = tmp_path / "k.npy"
    assert main(["kernel", "patch", "--kind", "biharmonic", "-y", "840", "--scale", "0.1",
                 "--laplacian", IDT, "-o", str(out)]) == 0
    expected = msk.biharmonic_kernel(mesh.with_laplacian(IDT), 840, scale=0.1).values
    np.testing.assert_allclose(np.load(out), expected, atol=1e-9)
    assert main(["info", "patch", "--laplacian", IDT]) == 0
    assert "laplacian: intrinsic-delaunay" in capsys.readouterr().out

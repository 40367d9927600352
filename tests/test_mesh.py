"""Mesh validation messages and topology helpers, against brute-force expectations."""

import numpy as np
import pytest

import msk
from msk import Mesh, MeshError
from msk.repair import repair

SQUARE_V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0.5, 0.5, 1]], float)
SQUARE_F = np.array([[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]])


def test_valid_open_pyramid():
    mesh = Mesh(SQUARE_V, SQUARE_F)
    assert mesh.n_vertices == 5 and mesh.n_faces == 4
    assert [sorted(loop.tolist()) for loop in mesh.boundary_loops] == [[0, 1, 2, 3]]
    assert mesh.V.dtype == np.float64 and mesh.F.dtype == np.int64


@pytest.mark.parametrize("change, message", [
    (lambda V, F: (np.where(np.arange(5)[:, None] == 3, np.nan, V), F), "vertex 3 has a non-finite"),
    (lambda V, F: (V, np.vstack([F, [[0, 1, 7]]])), "face 4 refers to vertex [0, 1, 7]"),
    (lambda V, F: (V, F[:, :2]), "faces must be triangles"),
    (lambda V, F: (V, np.hstack([F, F[:, :1]])), "faces must be triangles"),
    (lambda V, F: (V, np.vstack([F, [[2, 2, 4]]])), "face 4 repeats a vertex"),
    (lambda V, F: (np.vstack([V, [2, 0, 0]]), np.vstack([F, [[0, 1, 5]]])),
     "face 4 [0, 1, 5] is degenerate"),
    (lambda V, F: (V, np.vstack([F, [[4, 1, 0]]])), "faces 0 and 4 use the same vertices"),
    (lambda V, F: (np.vstack([V, [0.5, 0.5, -1]]), np.vstack([F, [[0, 4, 5]]])),
     "edge [0, 4] is shared by 3 faces"),
    (lambda V, F: (np.vstack([V, [9, 9, 9]]), F), "vertex 5 is used by no face"),
])
def test_invalid_input_names_the_first_offender(change, message):
    V, F = change(SQUARE_V.copy(), SQUARE_F.copy())
    with pytest.raises(MeshError) as err:
        Mesh(V, F, name="pyramid")
    assert message in str(err.value) and "pyramid" in str(err.value)
    assert isinstance(err.value, ValueError)


def _brute_ring(F, start, k):
    neighbours = {}
    for a, b, c in F.tolist():
        for u, v in [(a, b), (b, c), (c, a)]:
            neighbours.setdefault(u, set()).add(v)
            neighbours.setdefault(v, set()).add(u)
    ring = set(start)
    for _ in range(k):
        ring |= {v for u in ring for v in neighbours[u]}
    return sorted(ring)


@pytest.mark.parametrize("k", [0, 1, 2, 5])
def test_k_ring_matches_breadth_first_search(k):
    mesh = msk.load_mesh("cow")
    start = [10, 2000]
    assert mesh.ring(start, k).tolist() == _brute_ring(mesh.F, start, k)


def test_euler_characteristic_and_components():
    for mesh, chi in [(msk.sphere(3), 2), (msk.torus(), 0), (msk.patch(11), 1)]:
        assert mesh.n_vertices - len(mesh.edges) + mesh.n_faces == chi
    two = Mesh(np.vstack([msk.sphere(1).V, msk.sphere(1).V + 5]),
               np.vstack([msk.sphere(1).F, msk.sphere(1).F + 42]))
    assert two.n_components == 2
    assert np.bincount(two.component_labels).tolist() == [42, 42]


def test_boundary_loops_are_ordered_cycles():
    n = 9
    mesh = msk.patch(n)
    (loop,) = mesh.boundary_loops
    assert len(loop) == 4 * (n - 1)
    edges = {tuple(e) for e in mesh.edges.tolist()}
    for a, b in zip(loop, np.roll(loop, -1)):
        assert tuple(sorted((int(a), int(b)))) in edges
    assert len(msk.load_mesh("bunny10k").boundary_loops) == 5
    assert msk.torus().is_closed


def test_measures_of_a_grid():
    n, h = 11, 0.1
    mesh = msk.patch(n, size=1.0)
    assert mesh.area == pytest.approx(1.0)
    straight, diagonal = 2 * n * (n - 1), (n - 1) ** 2
    expected = (straight * h + diagonal * h * np.sqrt(2)) / (straight + diagonal)
    assert mesh.mean_edge_length == pytest.approx(expected)


def test_submesh_keeps_positions_and_maps_vertices():
    mesh = msk.load_mesh("cow")
    faces = np.isin(mesh.F, mesh.ring([100], 4)).all(axis=1)
    sub, vertex_map = mesh.submesh(faces)
    np.testing.assert_array_equal(sub.V, mesh.V[vertex_map])
    np.testing.assert_array_equal(vertex_map[sub.F], mesh.F[faces])


def test_repair_returns_valid_mesh_and_vertex_map():
    V = np.vstack([SQUARE_V, [9, 9, 9], [np.nan, 0, 0]])
    F = np.vstack([SQUARE_F, SQUARE_F[:1], [[6, 1, 2]]])
    with pytest.raises(MeshError):
        Mesh(V, F)
    fixed, old_to_new = repair(V, F)
    assert fixed.n_faces == 4
    assert old_to_new.tolist() == [0, 1, 2, 3, 4, -1, -1]
    np.testing.assert_array_equal(fixed.V, SQUARE_V)


def test_cow_coincident_vertices_stay_apart():
    mesh = msk.load_mesh("cow")
    assert mesh.n_vertices == 2904
    np.testing.assert_array_equal(mesh.V[44], mesh.V[2903])

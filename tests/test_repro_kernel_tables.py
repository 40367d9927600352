"""The kernel tables of the workflow (msk.repro.kernel_tables) against hand counts and theorems:
a unit square patch has area 1 and one boundary loop, an icosphere none; P_t at t >= t_max is 1
everywhere (C3); P_t in its nonneg form is nonnegative; small supports lie in the centre's two-ring
and P_t's grow through two-rings without losing vertices (C1, C2)."""

import numpy as np
import pytest

import msk
from msk.repro.kernel_tables import (
    FORMULATIONS,
    datasets_table,
    limits_table,
    solver_agreement_table,
    support_growth_table,
)

Y = 60   # the middle vertex of an 11 x 11 grid


@pytest.fixture(scope="module")
def patch():
    return msk.patch(n=11)


def test_datasets_table_counts_a_patch_and_a_sphere(patch):
    table = datasets_table([patch, msk.sphere(1)]).set_index("name")
    square = table.loc[patch.name]
    # an 11 x 11 grid of the unit square: 10 x 10 cells of two triangles
    assert square.vertices == 121 and square.faces == 200
    assert square.area == pytest.approx(1.0, abs=1e-12)
    assert square.boundary_loops == 1 and square.components == 1 and not square.closed
    ball = table.loc["sphere1"]
    # the icosahedron once subdivided: 12 + 30 vertices, 4 * 20 faces, closed
    assert ball.vertices == 42 and ball.faces == 80
    assert ball.boundary_loops == 0 and ball.closed


def test_limits_prebiharmonic_is_one_everywhere_at_and_beyond_t_max(patch):
    table = limits_table([patch], {patch.name: Y}, [1.0, 1.05], "clarabel")
    assert len(table) == 4 and set(table.kind) == {"prebiharmonic", "biharmonic"}
    p = table[table.kind == "prebiharmonic"]
    # C3: t_max of P_t is the area, and P_t = 1 there and beyond
    assert (p.max_abs_deviation <= 1e-5).all()
    beyond = table[table.scale > 1]
    assert beyond.certified.all()


def test_solver_agreement_rows_and_nonnegativity(patch):
    table = solver_agreement_table(patch, Y, [0.3], ["clarabel", "osqp"])
    assert len(table) == len(FORMULATIONS) * 2
    own = table[table.solver == "clarabel"]
    assert (own.max_abs_diff_vs_clarabel == 0).all()     # the reference is the same solve
    other = table[(table.solver == "osqp") & (table.certified_by == "osqp")]
    assert (other.max_abs_diff_vs_clarabel <= 1e-4).all()
    nonneg = table[table.formulation == "nonneg"]
    assert (nonneg.min_value >= -1e-7).all()              # f >= 0 is a constraint of that form
    certified = table[table.certified_by != "none"]
    assert (certified.kkt_worst <= 1e-5).all()


def test_support_growth_small_supports_stay_near_the_centre(patch):
    base = [0.02, 0.04, 0.08]       # the smallest: t = 2 vertex areas (t_max of P_t is the area)
    table = support_growth_table(patch, Y, base, 0.01, "clarabel", kinds=["prebiharmonic"])
    assert len(table) == len(base) and (table.kind == "prebiharmonic").all()
    assert np.allclose(table.scale, base) and np.allclose(table.t, np.array(base) * patch.area)
    two_ring = patch.ring([Y], 2)
    smallest = table.iloc[0]
    # the support at the smallest scale is inside the two-ring of y (area 25 / 100 of the square)
    assert 1 <= smallest.support_vertices <= len(two_ring)
    assert smallest.support_area_fraction <= patch.vertex_areas[two_ring].sum() / patch.area + 1e-12
    # C1: local; C2: from t to t (1 + eps) through the two-ring, no vertex lost; growing with t
    assert (table.support_area_fraction < 1).all()
    assert (table.outside_two_ring == 0).all() and (table.lost_vertices == 0).all()
    assert np.all(np.diff(table.support_vertices) >= 0)
    assert (table.kkt_worst <= 1e-5).all()


def test_support_growth_of_both_kinds_pairs_each_scale(patch):
    base = [0.1, 0.3]               # B_t's t_min is 2 vertex areas, 0.077 t_max here
    table = support_growth_table(patch, Y, base, 0.05, "clarabel")
    assert list(table.kind) == ["prebiharmonic"] * 2 + ["biharmonic"] * 2
    assert np.allclose(table.scale, base * 2) and (table.eps == 0.05).all()
    assert (table.support_area_fraction < 1).all() and (table.kkt_worst <= 1e-5).all()
    # C15 from the values: 1 at y, B_t of zero integral, P_t (nonneg form) nonnegative; B_t has
    # negative values, P_t's integral is not a constraint (0 in the table)
    assert (table.center_residual <= 1e-6).all()
    b, p = table[table.kind == "biharmonic"], table[table.kind == "prebiharmonic"]
    assert (b.integral_residual <= 1e-6).all() and (p.integral_residual == 0).all()
    assert (p.min_value >= -1e-7).all() and (b.min_value < -1e-3).all()

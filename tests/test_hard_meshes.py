"""The corpus of hard meshes (msk.repro.hard_meshes) and how the kernels fare on it.

Every kernel on a small hard mesh with solver "auto" must either come back with a certificate that
passed or raise msk.SolverError. Some cases fail today and are marked xfail (not strict) case by
case, with the reason: on these meshes the certificate's fixed tolerance (1e-5) is out of reach of
an interior-point answer (Clarabel stops at AlmostSolved, 1e-4 to 1e-2), so "auto" falls back to
cvxpy, whose "Solution may be inaccurate" UserWarning escapes, and which on the cow with needles
raises cvxpy's own SolverError through msk.kernel. A certificate whose tolerance follows the
conditioning is expected to turn them into passes.
"""

import warnings

import numpy as np
import pandas as pd
import pytest

import msk
from msk import qp
from msk.repro import hard_meshes as hm

SCALES = (1 / 64, 1 / 4)
SMALL = ("sphere3-needle-1e-6", "sphere3-needle-1e-9", "sphere3-cap", "sphere3-tiny-area",
         "cow-needles-1e-8")
CLEAN = {"sphere3": lambda: msk.sphere(3), "cow": lambda: msk.load_mesh("cow")}

# measured on this commit (vertex = the stiffest): the cases that raise SolverError, let cvxpy's
# SolverError through, or let a warning out
P, B = "prebiharmonic", "biharmonic"
SOLVER_ERROR_TODAY = {
    ("sphere3-needle-1e-6", P, 1 / 64), ("sphere3-needle-1e-6", P, 1 / 4),
    ("sphere3-needle-1e-6", B, 1 / 64), ("sphere3-needle-1e-6", B, 1 / 4),
    ("sphere3-needle-1e-9", P, 1 / 64), ("sphere3-needle-1e-9", B, 1 / 64),
    ("sphere3-needle-1e-9", B, 1 / 4),
    ("sphere3-cap", P, 1 / 64), ("sphere3-cap", P, 1 / 4), ("sphere3-cap", B, 1 / 4),
    ("cow-needles-1e-8", P, 1 / 64),
}
CVXPY_ESCAPES_TODAY = {("cow-needles-1e-8", P, 1 / 4), ("cow-needles-1e-8", B, 1 / 64),
                       ("cow-needles-1e-8", B, 1 / 4)}
WARNING_TODAY = SOLVER_ERROR_TODAY

ESCAPE = ("cvxpy.error.SolverError escapes msk.kernel: Clarabel's AlmostSolved answer misses the "
          "fixed tolerance, the fallback cvxpy:CLARABEL raises cvxpy's own error (qp._cvxpy does not "
          "catch it); expected to pass once the certificate's tolerance follows the conditioning")
NO_SOLVER_ERROR = ("SolverError today: the best answer (Clarabel AlmostSolved, worst KKT residual "
                   "1e-4 to 1e-2) misses the fixed tolerance 1e-5; expected to pass once the "
                   "certificate's tolerance follows the conditioning")
NO_WARNING = ("cvxpy's 'Solution may be inaccurate' UserWarning escapes from the cvxpy:CLARABEL "
              "fallback, which runs because no answer before it is certified")

CASES = [(name, kind, scale) for name in SMALL for kind in (P, B) for scale in SCALES]


def case(mark_if, reason):
    """The CASES, each marked xfail (not strict) if it is in ``mark_if``."""
    return [pytest.param(*c, id=f"{c[0]}-{c[1][:3]}-{c[2]:g}",
                         marks=[pytest.mark.xfail(strict=False, reason=reason)] if c in mark_if
                         else []) for c in CASES]


@pytest.fixture(scope="module")
def meshes():
    return {name: hm.build(name) for name in SMALL}


@pytest.fixture(scope="module")
def outcomes(meshes):
    """(mesh, kind, scale) -> (kernel or exception, warnings caught), each solved once."""
    found = {}
    for name, kind, scale in CASES:
        mesh = meshes[name]
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                result = msk.kernel(mesh, hm.stiffest_vertex(mesh), kind, scale=scale)
            except Exception as exc:  # noqa: BLE001  (the tests judge it)
                result = exc
        found[name, kind, scale] = (result, [str(w.message) for w in caught])
    return found


# ---- the builders ----------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["sphere3-needle-1e-6", "sphere3-needle-1e-9", "sphere3-cap",
                                  "sphere3-tiny-area", "cow-needles-1e-8", "cow-cap",
                                  "cow-tiny-area"])
def test_builders_give_valid_meshes_far_stiffer_than_the_clean_one(name):
    mesh = hm.build(name)
    clean = CLEAN[name.split("-")[0]]()
    assert isinstance(mesh, msk.Mesh) and mesh.name == name
    np.testing.assert_array_equal(mesh.F, clean.F)           # vertices moved, connectivity kept
    assert hm.stiffness(mesh) > 100 * hm.stiffness(clean)
    moved = np.flatnonzero((mesh.V != clean.V).any(axis=1))
    assert 1 <= len(moved) <= 7


def test_what_each_defect_does():
    E = lambda m: np.linalg.norm(m.V[m.edges[:, 0]] - m.V[m.edges[:, 1]], axis=1)  # noqa: E731
    needle = hm.build("sphere3-needle-1e-9")
    assert E(needle).min() < 2e-9 * E(needle).mean()
    tiny = hm.build("sphere3-tiny-area")
    assert tiny.vertex_areas.min() < 1e-7 * tiny.vertex_areas.mean()
    assert hm.stiffest_vertex(tiny) == 0 or 0 in tiny.ring([hm.stiffest_vertex(tiny)])
    cap = hm.build("sphere3-cap")
    V, F = cap.V, cap.F[np.flatnonzero((cap.F == 0).any(axis=1))[0]]
    a, b = (V[c] - V[0] for c in F if c != 0)
    assert np.degrees(np.arccos(a @ b / np.linalg.norm(a) / np.linalg.norm(b))) > 179.99
    cut = hm.build("cow-cut")
    assert len(cut.boundary_loops) == 1


@pytest.mark.parametrize("name", ["sphere3-needle-1e-9", "sphere3-cap", "sphere3-tiny-area",
                                  "cow-needles-1e-8", "cow-cut", "bunny-decimated5000"])
def test_builders_give_the_same_bytes_twice(name):
    first, second = hm.build(name), hm.build(name)
    assert first.V.tobytes() == second.V.tobytes() and first.F.tobytes() == second.F.tobytes()
    assert first.name == second.name == name


def test_an_unknown_name_lists_the_corpus():
    with pytest.raises(ValueError, match="sphere3-needle-1e-9"):
        hm.build("sphere3-needle")


# ---- kernels on the small hard meshes, solver "auto" --------------------------------------------

@pytest.mark.parametrize("name,kind,scale", case(CVXPY_ESCAPES_TODAY, ESCAPE))
def test_a_kernel_is_certified_or_raises_solver_error(outcomes, name, kind, scale, record_property):
    result, _ = outcomes[name, kind, scale]
    record_property("outcome", type(result).__name__ if isinstance(result, Exception)
                    else f"certified by {result.solver}")
    if isinstance(result, Exception):
        assert isinstance(result, msk.SolverError), f"{type(result).__module__}: {result}"
    else:
        assert result.certificate.passed
        assert result.values[result.y] == pytest.approx(1.0, abs=1e-6)


@pytest.mark.parametrize("name,kind,scale", case(SOLVER_ERROR_TODAY | CVXPY_ESCAPES_TODAY,
                                                 NO_SOLVER_ERROR))
def test_no_solver_error_on_the_hard_meshes(outcomes, name, kind, scale):
    result, _ = outcomes[name, kind, scale]
    assert not isinstance(result, Exception), f"{type(result).__name__}: {result}"
    assert result.certificate.passed


@pytest.mark.parametrize("name,kind,scale", case(WARNING_TODAY, NO_WARNING))
def test_no_warning_escapes(outcomes, name, kind, scale):
    _, caught = outcomes[name, kind, scale]
    assert caught == []


# ---- every method on one mesh ------------------------------------------------------------------

def test_method_table_has_a_row_per_call_and_an_honest_status(meshes):
    cfg = {"centres": ["stiffest"], "scales": [0.25], "solvers": ["auto", "clarabel", "cvxpy:MOSEK"],
           "whole_mesh_max_vertices": 1000, "heat_t": 0.01, "anchors": 3, "n_scales": 2,
           "cap_seconds": 3}
    table = hm.method_table(meshes["sphere3-tiny-area"], cfg)
    assert list(table.columns) == hm.COLUMNS
    assert (table.mesh == "sphere3-tiny-area").all() and (table.y == 0).all()
    methods = table.method.value_counts().to_dict()
    assert methods == {"kernel": 6, "tmax": 1, "global_biharmonic": 1, "heat": 2, "interpolate": 1,
                       "correspondence": 1}
    assert table.status.str.match(r"^(ok|SolverError: |error: |over cap|skipped: )").all()
    mosek = table[table.solver == "cvxpy:MOSEK"]
    unusable = hm.solver_available("cvxpy:MOSEK")
    assert mosek.status.str.startswith("skipped").all() == (unusable is not None)
    ok = table[(table.method == "kernel") & (table.status == "ok")]
    assert len(ok) >= 2 and (ok.kkt_worst <= 1e-5).all() and (ok.attempts >= 1).all()
    ran = table[~table.status.str.startswith(("skipped", "over cap"))]
    assert ran.warnings.notna().all() and ran.seconds.notna().all()
    assert pd.api.types.is_float_dtype(table.stiffness) and table.stiffness.iloc[0] > 1e10


def test_solvers_not_usable_here_are_named():
    assert hm.solver_available("auto") is None and hm.solver_available("clarabel") is None
    import cvxpy as cp

    assert (hm.solver_available("cvxpy:CLARABEL") is None) == ("CLARABEL" in cp.installed_solvers())
    assert set(qp.SOLVERS) >= {"cvxpy:MOSEK"}

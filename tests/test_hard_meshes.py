"""The corpus of hard meshes (msk.repro.hard_meshes) and how the kernels fare on it.

Every kernel on a small hard mesh with solver "auto" comes back certified, with no warning let out,
and within 1e-6 of an independent whole-mesh answer (cvxpy's Clarabel on the paper's form). Before
the certificate followed the conditioning (msk/certificate.py), 11 of these 20 cases raised
SolverError, 3 let cvxpy's own SolverError through msk.kernel and 11 let cvxpy's "Solution may be
inaccurate" UserWarning out.
"""

import warnings

import numpy as np
import pandas as pd
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

import msk
from msk import kkt, qp
from msk.certificate import SUPPORT_TOL, certify_problem
from msk.kernel import tmin
from msk.matching import MIN_BUDGET_FACTOR
from msk.repro import hard_meshes as hm

SCALES = (1 / 64, 1 / 4)
SMALL = ("sphere3-needle-1e-6", "sphere3-needle-1e-9", "sphere3-cap", "sphere3-tiny-area",
         "cow-needles-1e-8")
CLEAN = {"sphere3": lambda: msk.sphere(3), "cow": lambda: msk.load_mesh("cow")}
P, B = "prebiharmonic", "biharmonic"
CASES = [pytest.param(name, kind, scale, id=f"{name}-{kind[:3]}-{scale:g}")
         for name in SMALL for kind in (P, B) for scale in SCALES]


@pytest.fixture(scope="module")
def meshes():
    return {name: hm.build(name) for name in SMALL}


@pytest.fixture(scope="module")
def outcomes(meshes):
    """(mesh, kind, scale) -> (kernel or exception, warnings caught), each solved once."""
    found = {}
    for name, kind, scale in (c.values for c in CASES):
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
    assert mesh.quality.stiffness > 100 * clean.quality.stiffness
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

@pytest.mark.parametrize("name,kind,scale", CASES)
def test_every_kernel_is_certified_on_the_hard_meshes(outcomes, name, kind, scale):
    result, _ = outcomes[name, kind, scale]
    assert not isinstance(result, Exception), f"{type(result).__module__}: {result}"
    assert result.certificate.passed
    assert result.values[result.y] == pytest.approx(1.0, abs=1e-6)


@pytest.mark.parametrize("name,kind,scale", CASES)
def test_no_warning_escapes(outcomes, name, kind, scale):
    _, caught = outcomes[name, kind, scale]
    assert caught == []


@pytest.mark.parametrize("name,kind,scale", [c for c in CASES if "sphere3" in c.values[0]])
def test_kernels_agree_with_a_second_solver(meshes, outcomes, name, kind, scale):
    k, _ = outcomes[name, kind, scale]
    problem = qp.Problem(L=meshes[name].laplacian, w=np.asarray(meshes[name].vertex_areas), y=k.y,
                         t=k.t, zero_mean=kind == B, formulation=k.formulation)
    reference = qp.solve(problem, "cvxpy:CLARABEL", tight=True).f
    assert np.abs(k.values - reference).max() < 1e-6


# ---- every method on one mesh ------------------------------------------------------------------

def test_the_meshes_tables_gathered_are_the_table_of_one_job(meshes, tmp_path):
    # rule hard_mesh writes a table per mesh and rule hard_meshes gathers them: the CSV must have
    # the bytes of the meshes' tables concatenated in one job (floats to the last bit)
    cfg = {"centres": ["stiffest"], "scales": [0.25], "solvers": ["auto", "cvxpy:MOSEK"],
           "whole_mesh_max_vertices": 1000, "heat_t": 0.01, "expm_max_norm": 1e6, "anchors": 3,
           "n_scales": 2, "cap_seconds": 3}
    names = ("sphere3-cap", "sphere3-tiny-area")
    tables = [hm.method_table(meshes[name], cfg) for name in names]
    # t ||W^-1 L||_1 (1.7e7 and 3.5e9 here, a second computation of the norm) is over expm_max_norm:
    # expm is skipped, saying so
    for name, table in zip(names, tables, strict=True):
        mesh = meshes[name]
        A = sp.diags(np.sum(mesh.vertex_areas) / np.asarray(mesh.vertex_areas)) @ mesh.laplacian
        norm = 0.01 * spla.norm(A, 1)
        assert norm > 1e7
        expm = table[(table.method == "heat") & (table.solver == "expm")].status.item()
        assert expm == f"skipped: t ||W^-1 L||_1 = {norm:.2g} over expm_max_norm 1e+06"
    paths = [tmp_path / f"{k}.csv" for k in range(2)]
    for table, path in zip(tables, paths, strict=True):
        table.to_csv(path, index=False)
    together = pd.concat(tables, ignore_index=True)
    assert together.stiffness.nunique() == 2 and together.kkt_worst.notna().sum() == 4
    assert hm.gathered(paths).to_csv(index=False) == together.to_csv(index=False)


def test_method_table_has_a_row_per_call_and_an_honest_status(meshes):
    cfg = {"centres": ["stiffest"], "scales": [0.25], "solvers": ["auto", "clarabel", "cvxpy:MOSEK"],
           "whole_mesh_max_vertices": 1000, "heat_t": 0.01, "expm_max_norm": 1e12, "anchors": 3,
           "n_scales": 2, "cap_seconds": 3}
    table = hm.method_table(meshes["sphere3-tiny-area"], cfg)
    assert list(table.columns) == hm.COLUMNS
    assert (table.mesh == "sphere3-tiny-area").all() and (table.y == 0).all()
    methods = table.method.value_counts().to_dict()
    assert methods == {"kernel": 6, "tmax": 1, "global_biharmonic": 1, "heat": 4, "interpolate": 1,
                       "correspondence": 1}
    heat = table[table.method == "heat"].set_index("solver")
    assert list(heat.index) == ["auto", "expm", "rational", "spectral"]
    # ||W^-1 L||_1 t = 3.5e9 here: expm goes over the cap, auto takes rational, which conserves heat
    assert heat.status["expm"].startswith("over cap")
    assert heat.solver_used["auto"] == "rational" and heat.status["rational"] == "ok"
    assert heat.note["rational"] == "mass 1"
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


# ---- near t_min next to a needle ---------------------------------------------------------------

def _mirror(mesh):
    """(n,) the vertex of each vertex's mirror image under z -> -z (the icospheres and the needle
    builder, which moves vertex 0 within the plane z = 0, keep that symmetry exactly)."""
    from scipy.spatial import cKDTree

    distance, image = cKDTree(mesh.V).query(mesh.V * [1.0, 1.0, -1.0])
    assert distance.max() < 1e-12
    return image


def _dense_minimiser(problem, f, support_tol=SUPPORT_TOL):
    """A second formulation, dense (numpy's QR and least squares, not msk.kkt's sparse saddle-point
    LU): the minimiser of |W^-1/2 L g|^2 over g with the support and signs of ``f``, g_y = 1 and the
    mass of each side fixed to what a used-up budget gives it (B_t: t/2 - w_y on the positive side
    but y, -t/2 on the negative; P_t: t - w_y), as g = g0 + N z with g0 the least-norm values of
    those masses and N an orthonormal basis of the values of zero mass on each side; with the
    multipliers ``alpha`` (the positive side's gradient is -alpha) and ``beta`` (the negative
    side's is beta) read off the minimiser's gradient."""
    from msk.certificate import gradient

    L, w, y = problem.L.toarray(), problem.w, problem.y
    B = np.flatnonzero(np.abs(f) > support_tol)
    B = B[B != y]
    s = np.sign(f[B])
    sides = [(s > 0, problem.t / 2 - w[y]), (s < 0, -problem.t / 2)] if problem.zero_mean else \
        [(s > 0, problem.t - w[y])]
    g0, bases = np.zeros(len(B)), []
    for side, mass in sides:
        ws = w[B][side]
        g0[side] = mass * ws / (ws @ ws)
        complement = np.linalg.qr(ws[:, None], mode="complete")[0][:, 1:]
        basis = np.zeros((len(B), complement.shape[1]))
        basis[np.flatnonzero(side)] = complement
        bases.append(basis)
    N = np.hstack(bases)
    M = L[:, B] / np.sqrt(w)[:, None]
    d = -L[:, y] / np.sqrt(w)
    x = g0 + N @ np.linalg.lstsq(M @ N, d - M @ g0, rcond=None)[0]
    reference = np.zeros(problem.n)
    reference[B], reference[y] = x, 1.0
    g = gradient(problem.L, w, reference)
    alpha = -g[B][s > 0].mean()
    beta = g[B][s < 0].mean() if (s < 0).any() else np.inf
    return reference, alpha, beta, g


@pytest.mark.parametrize("name", ["sphere3-needle-1e-9", "sphere2-needle-1e-9"])
@pytest.mark.parametrize("kind", [B, P])
def test_kernel_near_tmin_next_to_a_needle(name, kind):
    """At the smallest budgets correspondence asks for (1.05 t_min, msk.matching) the budget keeps
    the needle's edge stretched: f' L W^-1 L f is 4e20 and 1e-10 of it decides where the negative
    mass goes. B_t raised SolverError there before msk.kkt (Clarabel: InsufficientProgress, worst
    residual 12.6; the polish's LDL' of Q = L W^-1 L: no fixed point); P_t was already certified.

    The kernel must be the minimiser to 1e-9 of a dense second formulation on its support, whose
    multipliers must meet the dual condition everywhere off it, and be as mirror symmetric as the
    mesh: on sphere3 the negative mass is split between two mirror vertices, 402 and 403 (-0.2707
    each), which 1e-10 of the objective tells from putting it all on one of them; that answer,
    0.27 off, passes the whole-mesh certificate as well (worst residual 5e-8), which measures
    residuals against the 1e23 of the gradient next to the needle."""
    mesh = hm.build(name)
    t = MIN_BUDGET_FACTOR * tmin(mesh, 0, kind)
    k = msk.kernel(mesh, 0, kind, t=t)
    assert k.certificate.passed
    problem = qp.Problem(L=mesh.laplacian, w=np.asarray(mesh.vertex_areas), y=0, t=t,
                         zero_mean=kind == B, formulation=k.formulation)
    reference, alpha, beta, g = _dense_minimiser(problem, k.values)
    assert np.abs(k.values - reference).max() < 1e-9
    off = np.abs(k.values) <= SUPPORT_TOL
    assert (g[off] >= -alpha).all()
    if kind == B:
        assert (g[off] <= beta).all()
    assert np.abs(k.values[_mirror(mesh)] - k.values).max() < 1e-9
    # the budget is used up and f_u, the needle's other end, takes the whole positive part
    assert mesh.vertex_areas @ np.abs(k.values) == pytest.approx(t, rel=1e-9)
    u = int(np.argmax(-mesh.laplacian[0].toarray().ravel()))
    assert (k.values > SUPPORT_TOL).sum() == 2 and k.values[u] > 0


@pytest.mark.parametrize("kind,scale", [(B, 1 / 16), (P, 1 / 16), (B, 1 / 4)])
def test_descent_agrees_with_a_second_solver_on_a_clean_mesh(kind, scale):
    """msk.kkt.descent in general, not only next to needles: on the icosphere (162 vertices)."""
    mesh = msk.sphere(2)
    t = scale * msk.tmax(mesh, 0, kind)
    problem = qp.Problem(L=mesh.laplacian, w=np.asarray(mesh.vertex_areas), y=0, t=t,
                         zero_mean=kind == B, formulation="exact" if kind == B else "nonneg")
    f, info = kkt.descent(problem)
    assert f is not None and certify_problem(problem, f).passed
    assert np.abs(f - qp.solve(problem, "cvxpy:CLARABEL", tight=True).f).max() < 1e-6


@pytest.mark.parametrize("factor", [1.05, 10.0])
@pytest.mark.parametrize("kind", [B, P])
def test_kernel_near_tmin_at_a_vertex_of_tiny_area(kind, factor):
    """sphere3-tiny-area: w_0 = 1.3e-10 against a mean area of 0.02, so near t_min the budget left
    after y is 1e-11 to 1e-9 and the kernel's values off y are 1e-10 to 3e-8: they are the kernel,
    not rounding. Every solver's answer was refused there (worst residual 1.0, SolverError) while
    the certificate read the support at the absolute SUPPORT_TOL; it now reads it relative to the
    largest value off y. The kernel must be the dense second formulation's minimiser on its support
    to 1e-12 (and to 1e-3 of those values), and a kernel with one of them doubled, or e_y alone,
    must fail."""
    mesh = hm.build("sphere3-tiny-area")
    t = factor * tmin(mesh, 0, kind)
    k = msk.kernel(mesh, 0, kind, t=t)
    assert k.certificate.passed
    off_y = np.abs(np.delete(k.values, 0)).max()
    assert 1e-11 < off_y < 1e-7
    problem = qp.kernel_problem(mesh, 0, kind, t)
    reference, _, _, _ = _dense_minimiser(problem, k.values, SUPPORT_TOL * off_y)
    # the stiffness (1e9 and more) leaves the values off y exact to about 1e-13 of the peak, which
    # is 1e-4 of them at 1.05 t_min
    assert np.abs(k.values - reference).max() < min(1e-12, 1e-3 * off_y)
    doubled = k.values.copy()
    doubled[np.argmax(np.abs(np.delete(k.values, 0))) + 1] *= 2
    assert not certify_problem(problem, doubled).passed
    alone = np.zeros(mesh.n_vertices)
    alone[0] = 1.0
    assert not certify_problem(problem, alone).passed

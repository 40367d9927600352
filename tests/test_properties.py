"""Property tests on random meshes: every kernel certifies, a wrong kernel does not, the limits hold."""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import msk
from msk.certificate import certify

BASE = msk.sphere(2)  # 162 vertices


@st.composite
def random_mesh(draw):
    """The icosphere with every vertex moved radially by up to 20% (seeded by hypothesis)."""
    seed = draw(st.integers(0, 2**31 - 1))
    radius = 1 + 0.2 * np.random.default_rng(seed).uniform(-1, 1, BASE.n_vertices)
    return msk.Mesh(BASE.V * radius[:, None], BASE.F, name=f"bumpy-{seed}")


SETTINGS = settings(max_examples=12, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(mesh=random_mesh(), y=st.integers(0, BASE.n_vertices - 1),
       scale=st.floats(0.05, 0.6), kind=st.sampled_from(["prebiharmonic", "biharmonic"]))
def test_kernels_certify_and_perturbed_kernels_do_not(mesh, y, scale, kind):
    k = msk.kernel(mesh, y, kind, scale=scale, solver="clarabel")
    assert k.certificate.passed
    auto = msk.kernel(mesh, y, kind, scale=scale)
    assert np.abs(auto.values - k.values).max() <= 1e-6
    # moving mass from y's neighbourhood breaks optimality: the certificate must see it
    wrong = k.values.copy()
    ring = mesh.ring([y], 1)
    wrong[ring[ring != y]] *= 0.9
    formulation = "exact" if kind == "biharmonic" else "nonneg"
    bad = certify(mesh.laplacian, mesh.vertex_areas, y, k.t, wrong,
                  zero_mean=kind == "biharmonic", formulation=formulation)
    assert not bad.passed


@SETTINGS
@given(mesh=random_mesh(), y=st.integers(0, BASE.n_vertices - 1))
def test_limits_on_random_meshes(mesh, y):
    p = msk.prebiharmonic_kernel(mesh, y, scale=1.2, solver="clarabel")
    assert np.abs(p.values - 1).max() <= 1e-6
    g = msk.global_biharmonic_kernel(mesh, y)
    b = msk.biharmonic_kernel(mesh, y, scale=1.2, solver="clarabel")
    assert np.abs(b.values - g.limit).max() <= 1e-6
    assert msk.tmax(mesh, y, "biharmonic") == np.float64(g.t_max)

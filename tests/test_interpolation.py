"""Kernel interpolation (msk.interpolation): anchors reproduced, constants, convergence, errors."""

import numpy as np
import pytest

import msk
from msk.geodesic import farthest_points
from msk.interpolation import interpolate

SIZES = [10, 40, 160]


@pytest.fixture(scope="module")
def sphere():
    """642 vertices; the data is z, a first spherical harmonic (smooth, zero mean)."""
    return msk.sphere(3)


def _rms(mesh, a, b):
    w = mesh.vertex_areas
    return float(np.sqrt(w @ (a - b) ** 2 / w.sum()))


def _fit(mesh, m, **options):
    anchors = farthest_points(mesh, m, seed=0)
    return anchors, interpolate(mesh, anchors, mesh.V[anchors, 2], return_details=True,
                                n_jobs=1, **options)


@pytest.fixture(scope="module")
def paper_default(sphere):
    """P_t at the paper's t = Area / m for m = 10 and 40."""
    return {m: _fit(sphere, m) for m in SIZES[:2]}


def test_anchors_reproduced_with_default_t(sphere, paper_default):
    for m, (anchors, fit) in paper_default.items():
        assert fit.t == pytest.approx(sphere.area / m)
        assert fit.residual < 1e-10
        assert np.abs(fit.values[anchors] - sphere.V[anchors, 2]).max() < 1e-10
        assert fit.coefficients.shape == (m,)
        # the P_t columns barely reach the other anchors at t = Area / m: M is near the identity
        assert 1.0 <= fit.condition < 10


def test_default_t_is_stationary_and_does_not_converge(sphere, paper_default):
    """With t = Area / m the supports shrink with the anchor spacing (stationary interpolation),
    so the error saturates: measured rms 0.149, 0.175, 0.170 for m = 10, 40, 160."""
    errors = [_rms(sphere, fit.values, sphere.V[:, 2]) for _, fit in paper_default.values()]
    assert min(errors) > 0.1
    assert errors[1] > 0.5 * errors[0]


def test_error_decreases_with_m_at_fixed_t(sphere):
    """At a fixed scale the error falls about tenfold per fourfold m (measured rms 0.021,
    0.0023, 0.0002 at scale 0.4); ask for threefold."""
    errors = []
    for m in SIZES:
        anchors, fit = _fit(sphere, m, scale=0.4)
        assert fit.residual < 1e-10
        errors.append(_rms(sphere, fit.values, sphere.V[:, 2]))
    assert errors[0] < 0.05
    assert errors[1] < errors[0] / 3 and errors[2] < errors[1] / 3


@pytest.mark.parametrize("kernel, options", [
    ("heat", {}), ("heat", {"t": 0.01}), ("global-biharmonic", {}), ("biharmonic", {}),
    ("biharmonic", {"t": 0.5}),
])
def test_other_kernels_reproduce_anchors(sphere, kernel, options):
    anchors, fit = _fit(sphere, 20, kernel=kernel, **options)
    assert fit.residual < 1e-10
    assert np.abs(fit.values[anchors] - sphere.V[anchors, 2]).max() < 1e-10
    if kernel == "heat":
        assert fit.t == options.get("t", 1 / (4 * 20))
    if kernel in ("biharmonic", "global-biharmonic"):
        # every column integrates to zero, so does the interpolant
        w = sphere.vertex_areas
        assert abs(w @ fit.values) < 1e-8 * (w @ np.abs(fit.values))


def test_global_biharmonic_converges(sphere):
    """G has no scale (non-stationary): it converges like P_t at scale 0.4 (measured rms 0.021,
    0.0023, 0.0002)."""
    errors = [_rms(sphere, _fit(sphere, m, kernel="global-biharmonic")[1].values,
                   sphere.V[:, 2]) for m in SIZES]
    assert errors[1] < errors[0] / 3 and errors[2] < errors[1] / 3


def test_constant_with_one_anchor_at_t_area(sphere):
    """At t >= Area, P_t = 1 everywhere: one anchor gives M = [[1]] and the constant back."""
    fit = interpolate(sphere, [17], [2.5], scale=1.5, return_details=True)
    np.testing.assert_array_equal(fit.values, np.full(sphere.n_vertices, 2.5))
    assert fit.coefficients.tolist() == [2.5] and fit.condition == 1.0


def test_singular_matrix_is_an_error(sphere):
    """At t >= Area every P_t column is 1, M = ones(m, m) has rank 1."""
    with pytest.raises(msk.KernelError, match="singular"):
        interpolate(sphere, [3, 200, 400], [1.0, 1.0, 1.0], t=2 * sphere.area)


@pytest.mark.parametrize("anchors, values, options, match", [
    ([0, 642], [1.0, 2.0], {}, "out of range"),
    ([-1, 5], [1.0, 2.0], {}, "out of range"),
    ([4, 9, 4], [1.0, 2.0, 3.0], {}, "vertex 4 is an anchor 2 times"),
    ([4, 9], [1.0, 2.0, 3.0], {}, "one value per anchor"),
    ([4, 9], [1.0, np.nan], {}, "finite"),
    ([4.0, 9.0], [1.0, 2.0], {}, "vertex indices"),
    ([4, 9], [1.0, 2.0], {"kernel": "gauss"}, "unknown kernel"),
    ([4, 9], [1.0, 2.0], {"kernel": "heat", "scale": 0.1}, "not scale"),
    ([4, 9], [1.0, 2.0], {"kernel": "global-biharmonic", "t": 0.1}, "no scale"),
    ([4, 9], [1.0, 2.0], {"scale": 0.1, "t": 0.1}, "at most one"),
])
def test_bad_requests(sphere, anchors, values, options, match):
    with pytest.raises(msk.KernelError, match=match):
        interpolate(sphere, anchors, values, **options)

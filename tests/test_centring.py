"""Centring measures (Figure 6, C12) on the flat patch, against circles drawn by hand."""

import numpy as np
import pytest

import msk
from msk.errors import KernelError
from msk.repro.centring import centring, isoline_distances, matched_kernel, support_area

CENTRE = 840           # (0.5, 0.5) on the 41 x 41 unit patch
OFFSET_VERTEX = 1004   # (0.6, 0.5): four grid steps along x


@pytest.fixture(scope="module")
def patch():
    return msk.patch()


def gaussian(mesh, centre, s=0.2):
    return np.exp(-((mesh.V[:, :2] - centre) ** 2).sum(axis=1) / s**2)


def test_isoline_of_a_radial_function_is_a_circle_about_y(patch):
    # f = exp(-r^2 / s^2): the isoline f = l is the circle r = s sqrt(-ln l); geodesics are straight
    f = gaussian(patch, patch.V[CENTRE, :2])
    d = isoline_distances(patch, f, CENTRE, 0.5, points=200)
    radius = 0.2 * np.sqrt(np.log(2))
    assert len(d) > 50
    assert d.mean() == pytest.approx(radius, rel=0.01)
    assert d.std() / d.mean() < 0.01


def test_off_centre_circle_spreads_the_distance_from_y(patch):
    # circle of radius rho about c, |c - y| = delta: the distance from y is |rho e(theta) + c - y|
    c = patch.V[OFFSET_VERTEX, :2]
    f = gaussian(patch, c)
    rho, delta = 0.2 * np.sqrt(np.log(2)), 0.1
    theta = np.linspace(0, 2 * np.pi, 20001)[:-1]
    exact = np.sqrt(rho**2 + delta**2 + 2 * rho * delta * np.cos(theta))
    d = isoline_distances(patch, f, CENTRE, 0.5, points=400)
    assert d.min() == pytest.approx(rho - delta, abs=0.01)
    assert d.max() == pytest.approx(rho + delta, abs=0.01)
    assert d.std() / d.mean() == pytest.approx(exact.std() / exact.mean(), rel=0.25)

    area = 0.1
    rows = centring(patch, f, CENTRE, area, levels=(0.5,), points=400)
    r = np.sqrt(area / np.pi)
    assert rows[0]["max_drift"] * r == pytest.approx(delta, abs=1e-9)        # the peak is vertex c
    # the half-maximum disc is symmetric about c on this grid: its centroid is c
    assert rows[0]["centroid_drift"] * r == pytest.approx(delta, abs=1e-3)


def test_thresholded_support_is_the_disc(patch):
    f = gaussian(patch, patch.V[CENTRE, :2])
    rho2 = 0.2**2 * np.log(1 / 0.3)                    # f >= 0.3 max inside r^2 <= rho^2
    assert support_area(patch, f, 0.3) == pytest.approx(np.pi * rho2, rel=0.05)
    with pytest.raises(KernelError, match="threshold"):
        support_area(patch, f, 1.5)
    with pytest.raises(KernelError, match="shape"):
        support_area(patch, f[:-1])


def test_matched_kernel_has_the_asked_support_area(patch):
    k, area = matched_kernel(patch, CENTRE, "prebiharmonic", 0.1, tol=0.03)
    assert area == pytest.approx(0.1, rel=0.03)
    assert area == pytest.approx(float(patch.vertex_areas[k.support].sum()))
    assert k.certificate.passed

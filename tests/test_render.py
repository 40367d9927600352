"""The software renderer against geometry worked out by hand: projected areas, occlusion, levels."""

import matplotlib.image
import numpy as np
import pytest

import msk
from msk.colormap import paper_colors
from msk.render import figure_grid, render, view_matrix

SIZE = 200                                  # image side in the tests, pixels


@pytest.fixture(scope="module")
def sphere():
    return msk.sphere(4)


def covered(image):
    return ~(image == 1.0).all(axis=2)


def disc(image):
    """Centre (row, col) and radius in pixels of the covered region's bounding box."""
    rows, cols = np.nonzero(covered(image))
    centre = ((rows.min() + rows.max() + 1) / 2, (cols.min() + cols.max() + 1) / 2)
    radius = (rows.max() + 1 - rows.min() + cols.max() + 1 - cols.min()) / 4
    return centre, radius


def chroma(rgb):
    """Colour with the brightness divided out: shading scales all channels alike."""
    rgb = np.asarray(rgb, float)
    return rgb / np.linalg.norm(rgb, axis=-1, keepdims=True)


def two_squares(near_value, far_value):
    """Unit square at z = 1 (vertices 0-3) over a larger one at z = 0 (vertices 4-7)."""
    V = np.array([[-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1],
                  [-2, -2, 0], [2, -2, 0], [2, 2, 0], [-2, 2, 0]], float)
    F = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]])
    values = np.array([near_value] * 4 + [far_value] * 4, float)
    return msk.Mesh(V, F), values


# ---- camera -----------------------------------------------------------------------------

def test_view_matrix_looks_along_the_stated_directions():
    # rows: right, up, towards the viewer
    np.testing.assert_allclose(view_matrix((0, 0)), [[0, 1, 0], [0, 0, 1], [1, 0, 0]], atol=1e-15)
    np.testing.assert_allclose(view_matrix((90, 0))[2], [0, 0, 1], atol=1e-15)
    np.testing.assert_allclose(view_matrix((0, 90))[2], [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(view_matrix((0, 0), up="y"), [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
                               atol=1e-15)
    R = view_matrix((23, -71), up="x")
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-14)
    assert np.linalg.det(R) == pytest.approx(1)
    # the up axis x: screen right is normal to it, screen up leans along it by cos(elev)
    assert R[0, 0] == pytest.approx(0, abs=1e-15)
    assert R[1, 0] == pytest.approx(np.cos(np.radians(23)))
    with pytest.raises(ValueError, match="rotation"):
        view_matrix(np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(ValueError):
        view_matrix((1, 2, 3))


# ---- coverage and background ------------------------------------------------------------

def test_sphere_covers_its_projected_disc_and_nothing_else(sphere):
    image = render(sphere, sphere.V[:, 2], view=(20, 35), size=(SIZE, SIZE + 40), isolines=0)
    assert image.shape == (SIZE + 40, SIZE, 3)
    (r0, c0), radius = disc(image)
    # the image centres the mesh; the unit sphere fills most of the narrower side
    assert abs(r0 - (SIZE + 40) / 2) <= 1 and abs(c0 - SIZE / 2) <= 1
    assert 0.8 * SIZE / 2 < radius <= SIZE / 2
    rows, cols = np.mgrid[:SIZE + 40, :SIZE] + 0.5
    distance = np.hypot(rows - r0, cols - c0)
    assert (image[distance > radius + 1.5] == 1.0).all()         # background exactly white
    assert covered(image)[distance < radius - 1.5].all()
    fraction = covered(image).mean()
    assert fraction == pytest.approx(np.pi * radius**2 / image[..., 0].size, rel=0.03)


def test_a_triangle_covers_half_its_bounding_box():
    # a right isosceles triangle seen face on: the covered pixels fill half of their bounding box,
    # the lower-left half below the hypotenuse (screen right is +y, screen up is -x from above)
    triangle = msk.Mesh([[0, 0, 0], [-1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    image = render(triangle, None, view=(90, 0), size=(SIZE, SIZE))
    inside = covered(image)
    rows, cols = np.nonzero(inside)
    box = inside[rows.min():rows.max() + 1, cols.min():cols.max() + 1]
    assert box.shape[0] == pytest.approx(box.shape[1], abs=1)
    assert box.mean() == pytest.approx(0.5, abs=0.02)
    assert box[-1, 0] and box[0, 0] and box[-1, -1] and not box[0, -1]


# ---- colours ----------------------------------------------------------------------------

def test_sphere_coloured_by_height_reads_red_top_green_middle_blue_bottom(sphere):
    z = sphere.V[:, 2]
    image = render(sphere, z, view=(0, 0), size=(SIZE, SIZE), isolines=0)
    (r0, c0), radius = disc(image)
    c = int(c0)
    for height in [0.8, 0.5, 0.0, -0.5, -0.8]:
        r = int(r0 - height * radius)
        # the pixel sees the point at height (within a pixel); its colour up to shading
        expected = paper_colors(np.array([height, 1.0, -1.0]))[0]
        np.testing.assert_allclose(chroma(image[r, c]), chroma(expected), atol=0.05)
    assert image[int(r0 - 0.8 * radius), c, 0] > 2 * image[int(r0 - 0.8 * radius), c, 2]
    assert image[int(r0 + 0.8 * radius), c, 2] > 2 * image[int(r0 + 0.8 * radius), c, 0]


def test_shading_darkens_towards_the_rim_and_lights_both_sides(sphere):
    image = render(sphere, None, view=(0, 0), size=(SIZE, SIZE))
    (r0, c0), radius = disc(image)
    row = image[int(r0), :, 0]
    gray = image[int(r0), int(c0)]
    assert gray[0] == gray[1] == gray[2] and 0.5 < gray[0] < 1
    assert row[int(c0 + 0.9 * radius)] < 0.8 * row[int(c0)]
    patch = msk.patch()
    above = render(patch, None, view=(90, 0), size=(64, 64))
    below = render(patch, None, view=(-90, 0), size=(64, 64))
    assert above[32, 32, 0] > 0.5
    assert below[32, 32, 0] == pytest.approx(above[32, 32, 0], rel=1e-6)


def test_scale_to_max_spans_the_legend_and_fixed_scale_does_not():
    mesh, _ = two_squares(0, 0)
    half = np.full(8, 0.5)
    scaled = render(mesh, half, view=(90, 0), size=(64, 64), isolines=0)
    fixed = render(mesh, half, view=(90, 0), size=(64, 64), isolines=0, scale_to_max=False)
    np.testing.assert_allclose(chroma(scaled[32, 32]), chroma(paper_colors([1.0, -1.0])[0]),
                               atol=0.02)
    np.testing.assert_allclose(chroma(fixed[32, 32]), chroma(paper_colors([0.5, 1, -1])[0]),
                               atol=0.02)


def test_nan_values_are_drawn_gray():
    mesh = msk.patch()
    values = mesh.V[:, 0] - 0.5
    values[mesh.V[:, 0] < 0.5] = np.nan
    image = render(mesh, values, view=(90, 0), size=(100, 100), isolines=0)
    # seen from above with azimuth 0, screen up is -x: the upper half (x < 0.5) has no values
    upper, lower = image[25, 50], image[80, 50]
    assert upper[0] == upper[1] == upper[2] and upper[0] < 0.95
    assert lower[0] > lower[2] + 0.2                               # x - 0.5 > 0: warm colours
    all_nan = render(mesh, np.full(mesh.n_vertices, np.nan), view=(90, 0), size=(50, 50))
    inside = all_nan[10:40, 10:40]
    np.testing.assert_array_equal(inside[..., 0], inside[..., 2])


# ---- occlusion --------------------------------------------------------------------------

def test_nearer_surface_wins():
    mesh, values = two_squares(1.0, -1.0)
    red, blue = paper_colors([1.0, -1.0])
    from_above = render(mesh, values, view=(90, 0), size=(80, 80), isolines=0)
    from_below = render(mesh, values, view=(-90, 0), size=(80, 80), isolines=0)
    np.testing.assert_allclose(chroma(from_above[40, 40]), chroma(red), atol=0.02)
    np.testing.assert_allclose(chroma(from_below[40, 40]), chroma(blue), atol=0.02)
    # outside the small square the big one shows from both sides
    np.testing.assert_allclose(chroma(from_above[40, 8]), chroma(blue), atol=0.02)


def surface_heights(mesh, xy):
    """(k, j) z of every crossing of the vertical lines through ``xy`` (k, 2) with the mesh,
    NaN-padded: ray casting by brute force, independent of the renderer."""
    T = mesh.V[mesh.F]                                                   # (m, 3, 3)
    e1, e2 = T[:, 1, :2] - T[:, 0, :2], T[:, 2, :2] - T[:, 0, :2]
    det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    d = xy[:, None, :] - T[None, :, 0, :2]                               # (k, m, 2)
    b1 = (d[..., 0] * e2[:, 1] - d[..., 1] * e2[:, 0]) / det
    b2 = (e1[:, 0] * d[..., 1] - e1[:, 1] * d[..., 0]) / det
    hit = (b1 >= 0) & (b2 >= 0) & (b1 + b2 <= 1)
    z = T[:, 0, 2] + b1 * (T[:, 1, 2] - T[:, 0, 2]) + b2 * (T[:, 2, 2] - T[:, 0, 2])
    return np.where(hit, z, np.nan)


def test_bunny_shows_the_nearest_layer_where_surfaces_overlap():
    bunny = msk.load_mesh("bunny")
    z = bunny.V[:, 2]
    size = 160
    # looking from +z with y up: screen right is +x, screen up is +y, nearer is larger z
    image = render(bunny, z, view=(0, 0), up="y", size=(size, size), isolines=0)
    rows, cols = np.nonzero(covered(image))
    lo, hi = bunny.V[:, :2].min(axis=0), bunny.V[:, :2].max(axis=0)
    unit = (hi[0] - lo[0]) / (cols.max() + 1 - cols.min())               # mesh units per pixel
    rng = np.random.default_rng(0)
    pick = rng.choice(len(rows), 100, replace=False)
    r, c = rows[pick], cols[pick]
    xy = np.column_stack([lo[0] + (c + 0.5 - cols.min()) * unit,
                          hi[1] - (r + 0.5 - rows.min()) * unit])
    # keep pixels with two layers far apart in depth, away from depth edges (framing is +-1 px)
    offsets = 2 * unit * np.array([[0, 0], [1, 0], [-1, 0], [0, 1], [0, -1]])
    heights = surface_heights(bunny, np.concatenate([xy + o for o in offsets]))
    front = np.fmax.reduce(heights, axis=1).reshape(5, -1)              # NaN where missed
    back = np.fmin.reduce(heights, axis=1).reshape(5, -1)
    top = np.abs(z).max()
    steady = np.ptp(front, axis=0) < 0.02 * top                        # NaN (a miss) is False
    layered = steady & (front[0] - back[0] > 0.4 * top)
    assert layered.sum() >= 20
    colours = chroma(image[r[layered], c[layered]])
    want_front = chroma(paper_colors(np.r_[front[0, layered], top, -top])[:-2])
    want_back = chroma(paper_colors(np.r_[back[0, layered], top, -top])[:-2])
    error_front = np.linalg.norm(colours - want_front, axis=1)
    error_back = np.linalg.norm(colours - want_back, axis=1)
    assert (error_front < error_back).all()
    assert np.median(error_front) < 0.05


# ---- isolines ---------------------------------------------------------------------------

@pytest.mark.parametrize("n_levels", [1, 6, 9])
def test_isolines_cross_a_vertical_line_once_per_level(sphere, n_levels):
    z = sphere.V[:, 2]
    image = render(sphere, z, view=(0, 0), size=(SIZE, SIZE), isolines=n_levels)
    bare = render(sphere, z, view=(0, 0), size=(SIZE, SIZE), isolines=0)
    (r0, c0), radius = disc(image)
    # an isoline blends the colour towards white, image = bare + alpha (1 - bare): recover alpha
    column, bare_column = image[:, int(c0)], bare[:, int(c0)]
    alpha = (column - bare_column).sum(axis=1) / np.maximum((1 - bare_column).sum(axis=1), 1e-9)
    assert alpha.min() >= -1e-9 and alpha.max() <= 1 + 1e-9
    on_line = alpha > 0.2
    starts = np.flatnonzero(np.diff(on_line.astype(int)) == 1) + 1
    assert len(starts) == n_levels
    # seen from the side, screen height is z: level k sits at z = -1 + 2k / (n + 1), i.e. at
    # row r0 - z radius (pixel i spans rows i .. i + 1)
    levels = -1 + 2 * np.arange(1, n_levels + 1) / (n_levels + 1)
    rows = np.arange(SIZE) + 0.5
    for level in levels:
        near = np.abs(rows - (r0 - level * radius)) <= 3
        centre = (rows[near] * alpha[near]).sum() / alpha[near].sum()
        assert centre == pytest.approx(r0 - level * radius, abs=0.75)
        assert 0.8 < alpha[near].sum() < 2.0                            # about a pixel wide


def test_an_isoline_range_sets_the_levels(sphere):
    # levels of [0, 1] with 3 lines: z = 0.25, 0.5, 0.75, all on the upper half of the sphere
    z = sphere.V[:, 2]
    image = render(sphere, z, view=(0, 0), size=(SIZE, SIZE), isolines=3, isoline_range=(0.0, 1.0))
    bare = render(sphere, z, view=(0, 0), size=(SIZE, SIZE), isolines=0)
    (r0, c0), radius = disc(image)
    column, bare_column = image[:, int(c0)], bare[:, int(c0)]
    alpha = (column - bare_column).sum(axis=1) / np.maximum((1 - bare_column).sum(axis=1), 1e-9)
    rows = np.arange(SIZE) + 0.5
    on_line = alpha > 0.2
    assert len(np.flatnonzero(np.diff(on_line.astype(int)) == 1)) == 3
    heights = (r0 - rows[on_line]) / radius                     # z of the rows on a line
    for level in (0.25, 0.5, 0.75):
        assert np.abs(heights - level).min() < 0.02


def test_no_isolines_when_asked_for_none(sphere):
    image = render(sphere, sphere.V[:, 2], view=(0, 0), size=(SIZE, SIZE), isolines=0)
    assert not (covered(image) & (image.min(axis=2) > 0.85)).any()


# ---- markers ----------------------------------------------------------------------------

def test_markers_are_drawn_only_where_visible():
    # the near square (z = 1) covers vertex 8 of the far square (z = 0) seen from above
    mesh, _ = two_squares(0.0, 0.0)
    V = np.vstack([mesh.V, [[0.5, 0.5, 0]]])
    F = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 8], [5, 6, 8], [6, 7, 8], [7, 4, 8]])
    layered = msk.Mesh(V, F)
    for view, marker, visible in [((90, 0), 8, False), ((-90, 0), 8, True), ((90, 0), 2, True),
                                  ((90, 0), 4, True)]:
        plain = render(layered, None, view=view, size=(80, 80))
        marked = render(layered, None, view=view, size=(80, 80), markers=[marker])
        changed = np.abs(marked - plain).max(axis=2) > 0.05
        assert changed.any() == visible, (view, marker)
        if visible:
            assert marked.min() < 0.25                                  # a dark ball
            assert changed.mean() < 0.02                                # a small one


# ---- output -----------------------------------------------------------------------------

def test_png_has_the_requested_size_and_the_pixels(tmp_path, sphere):
    path = tmp_path / "sphere.png"
    image = render(sphere, sphere.V[:, 0], size=(131, 77), path=path)
    written = matplotlib.image.imread(path)[..., :3]
    assert written.shape == (77, 131, 3)
    np.testing.assert_allclose(written, image, atol=1 / 255 + 1e-6)
    render(sphere, None, size=(90, 60), path=path, title="a title")
    assert matplotlib.image.imread(path).shape[:2] == (60, 90)
    assert [p.name for p in tmp_path.iterdir()] == ["sphere.png"]   # no temporary left over


def test_draws_into_a_matplotlib_axes(sphere):
    from matplotlib.figure import Figure

    ax = Figure().add_subplot()
    image = render(sphere, None, size=(40, 30), ax=ax, title="sphere")
    assert ax.get_title() == "sphere" and not ax.axison
    np.testing.assert_array_equal(ax.get_images()[0].get_array(), image)


def test_figure_grid_writes_one_png(tmp_path, sphere):
    images = [render(sphere, sphere.V[:, k], size=(60, 50)) for k in range(3)]
    path = figure_grid(images, ["x", "y", "z"], 2, tmp_path / "grid.png")
    h, w = matplotlib.image.imread(path).shape[:2]
    assert w == 2 * 60 and h > 2 * 50


def test_figure_grid_titles_grow_with_the_cells(tmp_path, sphere):
    # a 400-px cell gets a title band of 48 px (a 25-px font and the pad); a long title a smaller font
    image = render(sphere, sphere.V[:, 0], size=(400, 400))
    heights = [matplotlib.image.imread(figure_grid([image], [title], 1, tmp_path / "g.png")).shape[0]
               for title in ("short", "x" * 80)]
    assert heights == [448, 400 + round(1.6 * 400 / 48) + 8]


# ---- bad input --------------------------------------------------------------------------

def test_bad_input_raises_value_error_naming_the_problem(sphere):
    n = sphere.n_vertices
    with pytest.raises(ValueError, match=rf"\(5,\).*{n} vertices"):
        render(sphere, np.zeros(5))
    with pytest.raises(ValueError, match="infinite"):
        render(sphere, np.r_[np.inf, np.zeros(n - 1)])
    with pytest.raises(ValueError, match="marker vertex"):
        render(sphere, None, markers=[n])
    with pytest.raises(ValueError, match="size"):
        render(sphere, None, size=(0, 10))

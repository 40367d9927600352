"""Draw a triangle mesh coloured by a per-vertex scalar, in the paper's legend.

A small software rasterizer in numpy: orthographic camera, z-buffer, and per pixel the scalar and
the vertex normals interpolated with barycentric weights, so colours are smooth, isolines exact and
shading smooth. Dark red is large positive, green zero, dark blue large negative
(:mod:`msk.colormap`); white isolines are equally spaced in the function's range; lighting is a
two-sided Lambert light near the viewer; images are rendered at twice the size and averaged down.
matplotlib is imported only when a colour map, a PNG or an Axes is needed.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from msk.colormap import legend_colors
from msk.operators import vertex_normals

SUPERSAMPLE = 2                 # rendered at this many pixels per output pixel along each axis
NO_VALUE_GRAY = 0.8             # surface colour without values, or where a value is NaN
ISOLINE_WIDTH = 1.2             # output pixels
MARGIN = 0.04                   # empty border on each side, fraction of the image size
AMBIENT = 0.3                   # light reaching surfaces that face away from the lamp
LIGHT = np.array([-0.2, 0.3, 1.0]) / np.linalg.norm([-0.2, 0.3, 1.0])  # to the lamp, camera frame
OUTLINE_DARKNESS = 0.45         # silhouette pixels are multiplied by this (at supersampled size)
OUTLINE_DEPTH_JUMP = 10.0       # depth step between neighbours, in pixels, drawn as a silhouette
_CHUNK = 1 << 20                # candidate pixels rasterized at once
_CYCLIC = {"z": [0, 1, 2], "y": [1, 2, 0], "x": [2, 0, 1]}   # mesh axes read as (x, y, z)


def view_matrix(view, up: str = "z") -> np.ndarray:
    """The rotation from mesh coordinates to camera coordinates.

    Parameters
    ----------
    view : (elev, azim) in degrees, or array_like (3, 3)
        ``(elev, azim)`` as in matplotlib's 3D axes: the camera looks at the mesh from azimuth
        ``azim`` about the ``up`` axis and elevation ``elev`` above the plane normal to it, with
        ``up`` pointing up on screen. A (3, 3) rotation matrix is returned as it is.
    up : {"z", "y", "x"}
        The mesh axis that points up for ``(elev, azim)`` views (the bunny and cow are "y"); the
        other two follow cyclically (for "y": azimuth 0 looks from +z, azimuth 90 from +x).

    Returns
    -------
    R : (3, 3) float64
        Rows are the camera's right, up and towards-the-viewer directions in mesh coordinates, so
        ``V @ R.T`` gives camera coordinates (x right, y up, z larger nearer the viewer).

    Raises
    ------
    ValueError
        If ``view`` is neither two angles nor a proper rotation matrix.
    """
    view = np.asarray(view, dtype=np.float64)
    if view.shape == (3, 3):
        if not (np.allclose(view @ view.T, np.eye(3), atol=1e-6) and np.linalg.det(view) > 0):
            raise ValueError("a (3, 3) view must be a rotation matrix (orthonormal, det +1)")
        return view
    if up not in _CYCLIC:
        raise ValueError(f"up must be 'x', 'y' or 'z', got {up!r}")
    if view.shape != (2,):
        raise ValueError(f"view must be (elev_deg, azim_deg) or a (3, 3) rotation, got shape "
                         f"{view.shape}")
    elev, azim = np.radians(view)
    right = [-np.sin(azim), np.cos(azim), 0.0]
    up_dir = [-np.sin(elev) * np.cos(azim), -np.sin(elev) * np.sin(azim), np.cos(elev)]
    toward = [np.cos(elev) * np.cos(azim), np.cos(elev) * np.sin(azim), np.sin(elev)]
    return np.array([right, up_dir, toward])[:, _CYCLIC[up]]


def render(mesh, values=None, *, view=(10, -60), up: str = "z", size=(600, 600), isolines: int = 10,
           isoline_range=None, scale_to_max: bool = True, markers=None, ax=None, path=None,
           title: str | None = None) -> np.ndarray:
    """Render ``mesh`` coloured by per-vertex ``values`` (or plain gray) to an RGB image.

    Parameters
    ----------
    mesh : Mesh or any object with ``V`` (n, 3) and ``F`` (m, 3)
        Uses ``mesh.vertex_normals`` (n, 3) when present for shading.
    values : array_like (n,), optional
        A scalar per vertex; NaN means "no value" (drawn gray, and faces touching it too).
        Without values the mesh is drawn gray and shaded, with no isolines.
    view : (elev, azim) in degrees, or (3, 3) rotation
        See :func:`view_matrix`. The mesh is framed to fill the image, seen orthographically.
    up : {"z", "y", "x"}
        The mesh axis drawn upwards for an ``(elev, azim)`` view; see :func:`view_matrix`.
    size : (width, height)
        Output size in pixels.
    isolines : int
        Number of white isolines, at levels ``lo + k (hi - lo) / (isolines + 1)`` for
        ``k = 1 .. isolines`` where [lo, hi] is the range of the finite values; 0 for none.
    isoline_range : (lo, hi), optional
        The [lo, hi] of the levels instead (in the values' units, after ``scale_to_max``), so that
        several images of one figure share their isolines.
    scale_to_max : bool
        True: values are divided by their largest absolute value, so the legend spans dark blue
        (-max) to dark red (+max); a kernel scaled to max 1 keeps its values. False: values are
        read on the fixed legend [-1, 1] (beyond it clipped), so several images share one scale.
    markers : sequence of int, optional
        Vertex ids drawn as small dark spheres (a kernel's centre, anchors, landmarks), each only
        if the vertex is visible.
    ax : matplotlib Axes, optional
        The image is shown in it (axis off, equal aspect, ``title`` as its title).
    path : str or Path, optional
        The image is written there as a PNG of exactly ``size`` (``title`` drawn at the top).
    title : str, optional
        Used by ``ax`` and ``path`` only.

    Returns
    -------
    image : (height, width, 3) float64
        RGB in [0, 1]; the background is exactly white (1, 1, 1).

    Raises
    ------
    ValueError
        For values or markers that do not fit the mesh, infinite values, or a bad view or size.

    Examples
    --------
    >>> import msk
    >>> mesh = msk.patch(11)
    >>> image = msk.render(mesh, mesh.V[:, 0], size=(40, 30))
    >>> image.shape, image[0, 0].tolist()              # the corner is background
    ((30, 40, 3), [1.0, 1.0, 1.0])
    """
    V = np.asarray(mesh.V, dtype=np.float64)
    F = np.asarray(mesh.F, dtype=np.int64)
    width, height = _checked_size(size)
    v = _checked_values(values, len(V), scale_to_max)
    marker_ids = _checked_markers(markers, len(V))
    if isolines < 0:
        raise ValueError(f"isolines must be >= 0, got {isolines}")
    normals = mesh.vertex_normals if hasattr(mesh, "vertex_normals") else vertex_normals(V, F)

    W, H = SUPERSAMPLE * width, SUPERSAMPLE * height
    R = view_matrix(view, up)
    C = V @ R.T
    S, unit = _screen(C[:, :2], W, H)
    to_bary = _barycentric_maps(S, F)
    face, depth = _rasterize(S, C[:, 2], F, to_bary, W, H)

    image = np.ones((H * W, 3))
    pixels = np.flatnonzero(face >= 0)
    f = face[pixels]
    P = np.stack([pixels % W + 0.5, pixels // W + 0.5], axis=1)
    b12 = np.einsum("pij,pj->pi", to_bary[f], P - S[F[f, 0]])
    b = np.column_stack([1 - b12.sum(axis=1), b12])                     # (p, 3) barycentric

    n = np.einsum("pk,pkj->pj", b, (normals @ R.T)[F[f]])
    facing = np.cross(C[F[:, 1]] - C[F[:, 0]], C[F[:, 2]] - C[F[:, 0]])[:, 2] >= 0
    n *= np.where(facing[f], 1.0, -1.0)[:, None]                        # two-sided lighting
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    shade = AMBIENT + (1 - AMBIENT) * np.clip(n @ LIGHT, 0, 1)

    if v is None:
        image[pixels] = NO_VALUE_GRAY * shade[:, None]
    else:
        vp = np.einsum("pk,pk->p", b, v[F[f]])
        rgb = _legend_colors(vp) * shade[:, None]
        finite = v[np.isfinite(v)]
        lo, hi = (isoline_range if isoline_range is not None else
                  (finite.min(), finite.max()) if finite.size else (0.0, 0.0))
        alpha = _isoline_coverage(vp, f, v, F, to_bary, isolines, float(lo), float(hi))
        image[pixels] = rgb + alpha[:, None] * (1 - rgb)

    image = image.reshape(H, W, 3)
    _outline(image, depth.reshape(H, W), unit)
    if marker_ids is not None:
        _draw_markers(image, S[marker_ids], C[marker_ids, 2], depth.reshape(H, W), unit)
    image = image.reshape(height, SUPERSAMPLE, width, SUPERSAMPLE, 3).mean(axis=(1, 3))

    if ax is not None:
        ax.imshow(image, interpolation="antialiased")
        ax.set_axis_off()
        ax.set_aspect("equal")
        if title:
            ax.set_title(title)
    if path is not None:
        _write_png(image, path, title)
    return image


def figure_grid(images, titles, ncols: int, path) -> Path:
    """Lay several rendered images out in one PNG, ``ncols`` to a row, each under its title.

    Parameters
    ----------
    images : sequence of (h, w, 3) float arrays
        Images from :func:`render`, shown at one pixel per image pixel (cells sized to the largest).
    titles : sequence of str, or None
        One per image (``None`` for no titles); the font grows with the cells, a sixteenth of
        their width (smaller if the longest title would not fit), so that titles stay legible
        when a wide grid is shown scaled down.
    ncols : int
        Images per row.
    path : str or Path
        Where the PNG is written (atomically: to a temporary name, then renamed).

    Returns
    -------
    Path
        ``path``.
    """
    from matplotlib.figure import Figure

    if not images:
        raise ValueError("figure_grid needs at least one image")
    if titles is not None and len(titles) != len(images):
        raise ValueError(f"{len(titles)} titles for {len(images)} images")
    nrows = math.ceil(len(images) / ncols)
    h = max(img.shape[0] for img in images)
    w = max(img.shape[1] for img in images)
    dpi = 100
    # about 0.6 em per character of DejaVu Sans
    font_px = min(w / 16, w / (0.6 * max(map(len, titles)))) if titles else 0
    title_px = round(1.6 * font_px) + 8 if titles else 0     # + matplotlib's title pad, 6 pt
    fig = Figure(figsize=(ncols * w / dpi, nrows * (h + title_px) / dpi), dpi=dpi)
    for i, img in enumerate(images):
        r, c = divmod(i, ncols)
        ax = fig.add_axes((c / ncols, 1 - (r + 1) / nrows, 1 / ncols, h / (h + title_px) / nrows))
        ax.imshow(img, interpolation="antialiased")
        ax.set_axis_off()
        if titles is not None:
            ax.set_title(titles[i], fontsize=font_px * 72 / dpi)
    return _save(fig, path)


# ---- input checks -------------------------------------------------------------------------

def _checked_size(size) -> tuple[int, int]:
    width, height = (int(s) for s in size)
    if width < 1 or height < 1 or (width, height) != tuple(size):
        raise ValueError(f"size must be two positive integers (width, height), got {size}")
    return width, height


def _checked_values(values, n: int, scale_to_max: bool) -> np.ndarray | None:
    """(n,) values ready for the legend [-1, 1] (NaN kept), or None."""
    if values is None:
        return None
    v = np.asarray(values, dtype=np.float64)
    if v.shape != (n,):
        raise ValueError(f"values has shape {v.shape} ({v.size} entries) but the mesh has {n} "
                         "vertices; give one value per vertex")
    if np.isinf(v).any():
        raise ValueError(f"values are infinite at vertex {np.flatnonzero(np.isinf(v))[0]}")
    finite = v[np.isfinite(v)]
    top = np.abs(finite).max() if finite.size else 0.0
    return v / top if scale_to_max and top > 0 else v


def _checked_markers(markers, n: int) -> np.ndarray | None:
    if markers is None:
        return None
    ids = np.asarray(markers, dtype=np.int64).reshape(-1)
    bad = ids[(ids < 0) | (ids >= n)]
    if bad.size:
        raise ValueError(f"marker vertex {bad[0]} is out of range 0..{n - 1}")
    return ids


# ---- geometry -----------------------------------------------------------------------------

def _screen(XY: np.ndarray, W: int, H: int) -> tuple[np.ndarray, float]:
    """Camera (x, y) (n, 2) to pixel coordinates (n, 2): column, row (down), centred and fitted.

    Returns the coordinates and the mesh units per pixel.
    """
    lo, hi = XY.min(axis=0), XY.max(axis=0)
    unit = max((hi - lo) / (np.array([W, H]) * (1 - 2 * MARGIN)))
    unit = unit if unit > 0 else 1.0
    centre = (lo + hi) / 2
    S = np.empty_like(XY)
    S[:, 0] = W / 2 + (XY[:, 0] - centre[0]) / unit
    S[:, 1] = H / 2 - (XY[:, 1] - centre[1]) / unit
    return S, unit


def _barycentric_maps(S: np.ndarray, F: np.ndarray) -> np.ndarray:
    """(m, 2, 2) per face: maps ``p - s0`` (pixels) to barycentric weights (b1, b2).

    Faces that are edge-on (zero screen area) get NaN.
    """
    E = np.stack([S[F[:, 1]] - S[F[:, 0]], S[F[:, 2]] - S[F[:, 0]]], axis=2)   # columns e1, e2
    det = E[:, 0, 0] * E[:, 1, 1] - E[:, 0, 1] * E[:, 1, 0]
    det = np.where(np.abs(det) > 1e-12, det, np.nan)
    inv = np.empty_like(E)
    inv[:, 0, 0], inv[:, 0, 1] = E[:, 1, 1], -E[:, 0, 1]
    inv[:, 1, 0], inv[:, 1, 1] = -E[:, 1, 0], E[:, 0, 0]
    return inv / det[:, None, None]


def _bucket(extent: np.ndarray) -> np.ndarray:
    """Box sides rounded up (at most 25 % for sides > 8) so that few distinct sizes remain."""
    step = 2 ** np.maximum(np.floor(np.log2(np.maximum(extent, 1))) - 2, 0).astype(np.int64)
    return -(-extent // step) * step


def _rasterize(S: np.ndarray, Z: np.ndarray, F: np.ndarray, to_bary: np.ndarray, W: int,
               H: int) -> tuple[np.ndarray, np.ndarray]:
    """Z-buffer the faces: the nearest face and its depth at every pixel centre.

    Triangles are grouped by the size of their pixel bounding box, and each group is tested
    against all pixels of its boxes at once.

    Parameters
    ----------
    S : (n, 2) pixel coordinates of the vertices (column, row; pixel (r, c) has centre c+.5, r+.5)
    Z : (n,) depth, larger nearer
    F : (m, 3) faces
    to_bary : (m, 2, 2) from :func:`_barycentric_maps`
    W, H : image size in pixels

    Returns
    -------
    face : (H*W,) int64, face id per pixel (row-major), -1 for background
    depth : (H*W,) float64, depth per pixel, -inf for background
    """
    T = S[F]                                                        # (m, 3, 2)
    lo = np.maximum(np.ceil(T.min(axis=1) - 0.5), 0).astype(np.int64)
    hi = np.minimum(np.floor(T.max(axis=1) - 0.5), [W - 1, H - 1]).astype(np.int64)
    extent = hi - lo + 1
    live = np.flatnonzero((extent > 0).all(axis=1) & np.isfinite(to_bary[:, 0, 0]))
    bw, bh = _bucket(extent[live, 0]), _bucket(extent[live, 1])
    key = bw * (H + W) + bh

    dz = np.stack([Z[F[:, 1]] - Z[F[:, 0]], Z[F[:, 2]] - Z[F[:, 0]]], axis=1)   # (m, 2)
    tol = 1e-9                              # pixels on a shared edge belong to both faces
    frag_pixel, frag_depth, frag_face = [], [], []
    order = np.argsort(key, kind="stable")
    starts = np.flatnonzero(np.r_[True, np.diff(key[order]) != 0])
    for group in np.split(order, starts[1:]):
        gw, gh = int(bw[group[0]]), int(bh[group[0]])
        per_chunk = max(1, _CHUNK // (gw * gh))
        for k in range(0, len(group), per_chunk):
            fc = live[group[k:k + per_chunk]][:, None, None]           # (c, 1, 1) face ids
            cols = lo[fc, 0] + np.arange(gw)                            # (c, 1, gw)
            rows = lo[fc, 1] + np.arange(gh)[:, None]                   # (c, gh, 1)
            dx, dy = cols + 0.5 - T[fc, 0, 0], rows + 0.5 - T[fc, 0, 1]
            b1 = to_bary[fc, 0, 0] * dx + to_bary[fc, 0, 1] * dy      # (c, gh, gw)
            b2 = to_bary[fc, 1, 0] * dx + to_bary[fc, 1, 1] * dy
            inside = ((b1 >= -tol) & (b2 >= -tol) & (b1 + b2 <= 1 + tol)
                      & (cols <= hi[fc, 0]) & (rows <= hi[fc, 1]))
            z = Z[F[fc, 0]] + b1 * dz[fc, 0] + b2 * dz[fc, 1]
            frag_pixel.append((rows * W + cols)[inside])
            frag_depth.append(z[inside])
            frag_face.append(np.broadcast_to(fc, inside.shape)[inside])

    face = np.full(H * W, -1, dtype=np.int64)
    depth = np.full(H * W, -np.inf)
    if not frag_pixel:
        return face, depth
    p, z, fid = np.concatenate(frag_pixel), np.concatenate(frag_depth), np.concatenate(frag_face)
    np.maximum.at(depth, p, z)
    nearest = z == depth[p]
    face[p[nearest]] = fid[nearest]           # equal-depth ties: any of them, all are correct
    return face, depth


# ---- colour, isolines, outline, markers ---------------------------------------------------

def _legend_colors(values: np.ndarray) -> np.ndarray:
    """(p, 3) RGB of values on the legend [-1, 1] (:func:`msk.colormap.legend_colors`); NaN gray."""
    rgb = legend_colors(values)
    rgb[np.isnan(values)] = NO_VALUE_GRAY
    return rgb


def _isoline_coverage(vp: np.ndarray, f: np.ndarray, v: np.ndarray, F: np.ndarray,
                      to_bary: np.ndarray, isolines: int, lo: float, hi: float) -> np.ndarray:
    """(p,) how much of each pixel an isoline covers, from its distance in pixels to the nearest
    of the levels ``lo + k (hi - lo) / (isolines + 1)``: the value's distance to the level over the
    face's screen gradient of the value."""
    step = (hi - lo) / (isolines + 1)
    if not (isolines and step > 0):
        return np.zeros(len(vp))
    first = lo + step
    d = np.stack([v[F[:, 1]] - v[F[:, 0]], v[F[:, 2]] - v[F[:, 0]]], axis=1)     # (m, 2)
    gradient = np.linalg.norm(np.einsum("mji,mj->mi", to_bary, d), axis=1)      # value / pixel
    k = np.clip(np.round((vp - first) / step), 0, isolines - 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        distance = np.abs(vp - (first + k * step)) / gradient[f]
    half = SUPERSAMPLE * ISOLINE_WIDTH / 2
    return np.nan_to_num(np.clip(half + 0.5 - distance, 0, 1))


def _outline(image: np.ndarray, depth: np.ndarray, unit: float) -> None:
    """Darken, in place, the silhouettes in ``image`` (H, W, 3).

    Marked are covered pixels next to the background and, where the depth ``depth`` (H, W; -inf
    for background) jumps by more than ``OUTLINE_DEPTH_JUMP`` pixels (``unit`` mesh units each)
    between neighbours, the farther pixel (a surface passing behind an occluding contour).
    """
    H, W = depth.shape
    jump = OUTLINE_DEPTH_JUMP * unit
    padded = np.pad(depth, 1, constant_values=-np.inf)
    edge = np.zeros(depth.shape, bool)
    for dr, dc in [(0, 1), (2, 1), (1, 0), (1, 2)]:                    # up, down, left, right
        neighbour = padded[dr:dr + H, dc:dc + W]
        edge |= np.isneginf(neighbour) | (neighbour > depth + jump)
    image[edge & np.isfinite(depth)] *= OUTLINE_DARKNESS


def _draw_markers(image: np.ndarray, S: np.ndarray, Z: np.ndarray, depth: np.ndarray,
                  unit: float) -> None:
    """Draw visible markers, in place, as dark shaded balls with a white rim on ``image`` (H, W, 3).

    A marker at pixel position ``S`` (k, 2) and depth ``Z`` (k,) is visible when the z-buffer
    ``depth`` (H, W) in its 3 x 3 pixels holds a surface within two output pixels (``unit`` mesh
    units per pixel) of its depth.
    """
    H, W = depth.shape
    radius = SUPERSAMPLE * max(3.0, min(H, W) / SUPERSAMPLE / 100)
    rim = SUPERSAMPLE * 1.0
    for (x, y), z in sorted(zip(S, Z, strict=True), key=lambda m: m[1]):     # far ones first
        c, r = int(x), int(y)
        near = depth[max(r - 1, 0):r + 2, max(c - 1, 0):c + 2]
        if not (np.abs(near - z) <= 2 * SUPERSAMPLE * unit).any():
            continue
        r0, r1 = max(int(y - radius - rim) - 1, 0), min(int(y + radius + rim) + 2, H)
        c0, c1 = max(int(x - radius - rim) - 1, 0), min(int(x + radius + rim) + 2, W)
        yy, xx = np.mgrid[r0:r1, c0:c1] + 0.5
        dx, dy = (xx - x) / radius, (y - yy) / radius                      # ball frame, y up
        d = np.hypot(dx, dy) * radius                                       # pixels from centre
        n = np.stack([dx, dy, np.sqrt(np.clip(1 - dx**2 - dy**2, 0, 1))], axis=-1)
        ball = (0.05 + 0.35 * np.clip(n @ LIGHT, 0, 1))[..., None]
        patch = image[r0:r1, c0:c1]
        for cover, colour in [(radius + rim + 0.5 - d, 1.0), (radius + 0.5 - d, ball)]:
            cover = np.clip(cover, 0, 1)[..., None]
            patch[:] = patch * (1 - cover) + colour * cover


# ---- writing ------------------------------------------------------------------------------

def _write_png(image: np.ndarray, path, title: str | None) -> Path:
    """Write ``image`` (h, w, 3) as a PNG of exactly w x h pixels, ``title`` at the top."""
    from matplotlib.figure import Figure

    h, w = image.shape[:2]
    dpi = 100
    fig = Figure(figsize=(w / dpi, h / dpi), dpi=dpi)
    fig.figimage(np.clip(image, 0, 1), origin="upper")
    if title:
        fig.text(0.5, 1 - 6 / h, title, ha="center", va="top", fontsize=12)
    return _save(fig, path)


def _save(fig, path) -> Path:
    """Save a matplotlib Figure as PNG at ``path``, atomically (:func:`msk.io.atomic_path`)."""
    from msk.io import atomic_path

    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=fig.dpi)
    return Path(path)

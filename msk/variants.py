"""Mesh variants for the robustness experiments (Figure 5; claims C5, C6, C8), and the tools to
compare a kernel on a mesh with the kernel on its variant.

Every variant function returns a :class:`Variant`: the new mesh, a vertex correspondence with the
original and a description. Random variants take a ``seed`` and are deterministic given it.

- same connectivity (``vertex_map`` is the identity): :func:`noisy`, :func:`rigid`,
  :func:`scaled`, :func:`bent`, :func:`human_pose`;
- new connectivity: :func:`decimated` (fast_simplification), :func:`subdivided` (pymeshlab,
  midpoint or butterfly), :func:`remeshed` (pymeshlab isotropic remeshing, to a size or an edge
  length), :func:`plane_cut` (pymeshlab planar section, optionally remeshed),
  :func:`submesh_around` (the exact vertex-sharing part).

Functions move between a mesh and its variant with :func:`transfer` (through the vertex map where
one exists, else by closest point and barycentric interpolation); :func:`compare` measures two
kernels on the same mesh.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from msk import human, meshlab
from msk.datasets import DATASETS, load_mesh
from msk.errors import MeshError
from msk.mesh import Mesh, compact


@dataclass(frozen=True)
class Variant:
    """A mesh made from an original mesh, and how its vertices correspond.

    Attributes
    ----------
    mesh : Mesh
        The variant.
    vertex_map : (n_variant,) int64 or None
        ``vertex_map[j]`` is the original vertex that variant vertex ``j`` corresponds to, -1
        where there is none (a vertex created by a cut or a subdivision); None when no vertex
        corresponds (a remeshed part: use :func:`transfer` by closest point). The positions of
        corresponding vertices may differ (noise, deformations, decimation's vertex placement).
    description : str
        What was done, with its parameters.
    distortion : dict or None
        For variants with the original's connectivity: ``median``, ``p95`` and ``max`` of
        ``|l'/l - 1|`` over the edges (dimensionless), see :func:`edge_distortion`.
    fine_to_coarse : (n_original,) int64 or None
        Decimation only: the variant vertex each original vertex was collapsed into.
    """

    mesh: Mesh
    vertex_map: np.ndarray | None
    description: str
    distortion: dict | None = None
    fine_to_coarse: np.ndarray | None = None

    def inverse_map(self, n_original: int) -> np.ndarray:
        """(n_original,) int64: the variant vertex of each original vertex, -1 where none.

        Pass it as ``vertex_map`` to :func:`transfer` from the variant to the original mesh.
        """
        if self.vertex_map is None:
            raise ValueError(f"{self.description}: no vertex corresponds to the original; "
                             "transfer by closest point (vertex_map=None)")
        inverse = np.full(n_original, -1, np.int64)
        has = self.vertex_map >= 0
        inverse[self.vertex_map[has]] = np.flatnonzero(has)
        return inverse


def edge_distortion(mesh: Mesh, V) -> dict:
    """Relative change of the edge lengths of ``mesh`` when its vertices move to ``V``.

    Parameters
    ----------
    mesh : Mesh
    V : (n, 3) array_like
        New positions of the vertices of ``mesh`` (same connectivity).

    Returns
    -------
    dict
        ``median``, ``p95``, ``max`` of ``|l'/l - 1|`` over the unique edges (dimensionless).
    """
    E = mesh.edges
    V = np.asarray(V, dtype=np.float64)
    before = np.linalg.norm(mesh.V[E[:, 0]] - mesh.V[E[:, 1]], axis=1)
    change = np.abs(np.linalg.norm(V[E[:, 0]] - V[E[:, 1]], axis=1) / before - 1)
    return {"median": float(np.median(change)), "p95": float(np.percentile(change, 95)),
            "max": float(change.max())}


def _same_connectivity(mesh: Mesh, V, kind: str, details: str) -> Variant:
    moved = Mesh(V, mesh.F, name=f"{mesh.name}-{kind}")
    return Variant(moved, np.arange(mesh.n_vertices), f"{kind}: {details}",
                   edge_distortion(mesh, moved.V))


# ---- variants with the original connectivity ------------------------------------------------

def noisy(mesh: Mesh, sigma: float, *, seed, direction: str = "normal") -> Variant:
    """Gaussian noise on the vertex positions.

    Parameters
    ----------
    mesh : Mesh
    sigma : float
        Standard deviation as a fraction of ``mesh.mean_edge_length`` (the experiments sweep 0.05
        to 0.5).
    seed : int
        Seed of ``numpy.random.default_rng``.
    direction : "normal" or "isotropic"
        "normal": each vertex moves along its unit normal by ``N(0, h^2)``, with
        ``h = sigma * mean_edge_length``; "isotropic": by ``N(0, h^2 I_3)`` (each coordinate has
        standard deviation ``h``, the displacement length ``sqrt(3) h`` in RMS).

    Raises
    ------
    MeshError
        If the noise makes a face degenerate; the message names ``sigma``.
    """
    rng = np.random.default_rng(seed)
    h = sigma * mesh.mean_edge_length
    if direction == "normal":
        D = h * rng.standard_normal(mesh.n_vertices)[:, None] * mesh.vertex_normals
    elif direction == "isotropic":
        D = h * rng.standard_normal((mesh.n_vertices, 3))
    else:
        raise ValueError(f"unknown noise direction {direction!r}; choose 'normal' or 'isotropic'")
    details = (f"{direction} Gaussian noise, sigma {sigma:g} x mean edge length ({h:.4g}), "
               f"seed {seed}")
    try:
        return _same_connectivity(mesh, mesh.V + D, "noisy", details)
    except MeshError as exc:
        raise MeshError(f"{mesh.name}: noise with sigma = {sigma:g} x mean edge length (seed "
                        f"{seed}) makes the mesh invalid: {exc}") from exc


def rigid(mesh: Mesh, *, seed) -> Variant:
    """A uniformly random rotation and a translation by ``N(0, d^2 I_3)``, d the bounding-box
    diagonal. Edge lengths are unchanged up to rounding."""
    rng = np.random.default_rng(seed)
    # QR of a Gaussian matrix with R's diagonal made positive is uniform on O(3); flipping a
    # column of the reflections makes it uniform on the rotations
    Q, R = np.linalg.qr(rng.standard_normal((3, 3)))
    Q = Q * np.sign(np.diag(R))
    if np.linalg.det(Q) < 0:
        Q[:, 0] = -Q[:, 0]
    shift = rng.standard_normal(3) * np.linalg.norm(np.ptp(mesh.V, axis=0))
    return _same_connectivity(mesh, mesh.V @ Q.T + shift, "rigid",
                              f"random rotation and translation, seed {seed}")


def scaled(mesh: Mesh, factor: float) -> Variant:
    """Positions multiplied by ``factor`` > 0 (about the origin): every ``|l'/l - 1|`` is
    ``|factor - 1|``."""
    if not factor > 0:
        raise ValueError(f"scale factor must be > 0, got {factor}")
    return _same_connectivity(mesh, factor * mesh.V, "scaled", f"by {factor:g}")


def bent(mesh: Mesh, *, angle_deg: float, axis=None) -> Variant:
    """Bend the whole mesh around a cylinder: a near-isometric deformation for thin shapes.

    The frame is centred at the vertex centroid: ``a`` is the unit bend axis, ``u`` the direction
    perpendicular to ``a`` along which the mesh is longest (the principal axis of the positions
    projected onto the plane normal to ``a``), and ``w = a x u``. A point at ``x = p.u``,
    ``z = p.w`` is wrapped onto the circle of radius ``R - z`` about the line ``z = R`` (parallel
    to ``a``): ``x -> (R - z) sin(x/R)`` along ``u``, ``z -> R - (R - z) cos(x/R)`` along ``w``,
    with ``R = extent_u / angle`` so that the two ends turn by ``angle_deg`` in total.

    The neutral plane ``z = 0`` keeps its lengths exactly (a flat strip is bent isometrically);
    elsewhere lengths along ``u`` stretch by ``|z| / R``, so the distortion grows with the
    thickness of the shape in the ``w`` direction and with the angle.

    Parameters
    ----------
    mesh : Mesh
    angle_deg : float
        Total bend angle in degrees, 0 < angle_deg < 360.
    axis : (3,) array_like, optional
        Bend axis direction; default the middle principal axis of the vertex positions (so that
        ``u`` is the longest and ``w`` the thinnest direction). Reversing it reverses the bend.

    Raises
    ------
    ValueError
        If the angle is out of range, or so large that ``R`` is below the thickness (some
        ``z >= R``, which would turn the mesh inside out).
    """
    if not 0 < angle_deg < 360:
        raise ValueError(f"angle_deg must be in (0, 360), got {angle_deg}")
    X = mesh.V - mesh.V.mean(axis=0)
    if axis is None:
        a = np.linalg.eigh(X.T @ X)[1][:, 1]
    else:
        a = np.asarray(axis, dtype=np.float64)
        a = a / np.linalg.norm(a)
    flat = X - np.outer(X @ a, a)
    u = np.linalg.eigh(flat.T @ flat)[1][:, 2]
    w = np.cross(a, u)
    x, z = X @ u, X @ w
    R = np.ptp(x) / np.radians(angle_deg)
    if z.max() >= R:
        raise ValueError(f"bend of {angle_deg} degrees: radius {R:.4g} is below the thickness "
                         f"{z.max():.4g} of the mesh along w; use a smaller angle")
    r, phi = R - z, x / R
    V = mesh.V + np.outer(r * np.sin(phi) - x, u) + np.outer(R - r * np.cos(phi) - z, w)
    return _same_connectivity(mesh, V, "bent", f"{angle_deg:g} degrees about axis "
                                               f"{np.round(a, 3).tolist()}, radius {R:.4g}")


def human_pose(pose: int) -> Variant:
    """The data set ``human-pose-<pose>`` as a variant of ``human`` (same vertex ids).

    ``distortion`` is :func:`msk.human.edge_length_distortion`.
    """
    name = f"human-pose-{pose}"
    if name not in DATASETS:
        raise ValueError(f"human pose {pose!r} does not exist; poses are 1 to {human.N_POSES}")
    mesh = load_mesh(name)
    return Variant(mesh, np.arange(mesh.n_vertices), f"{name}: {DATASETS[name].description}",
                   human.edge_length_distortion(pose))


# ---- variants with new connectivity -----------------------------------------------------------

def decimated(mesh: Mesh, n_vertices: int, *, seed=None) -> Variant:
    """Quadric edge-collapse decimation with fast_simplification to about ``n_vertices``.

    fast_simplification's target counts faces; it is set from Euler's formula
    (faces = 2 vertices - boundary edges - 2 chi) and corrected up to three times until the
    vertex count is within 1 % of ``n_vertices``. The vertex map comes from replaying the
    collapses (``fast_simplification.replay_simplification``).

    Parameters
    ----------
    mesh : Mesh
    n_vertices : int
        Target vertex count, 4 <= n_vertices < mesh.n_vertices.
    seed : int, optional
        None decimates the faces in their order; a seed shuffles the face order first, which
        changes the order of the collapses and so gives a different decimation per seed.

    Returns
    -------
    Variant
        ``vertex_map[j]`` is the original vertex that survived as vertex ``j`` (its position is
        moved by the collapses); ``fine_to_coarse[i]`` the vertex original vertex ``i`` was
        collapsed into.

    Raises
    ------
    MeshError
        If the simplifier's result is not a valid mesh (e.g. duplicate faces or an edge on more
        than two faces); the message names the target and seed to change.
    """
    import fast_simplification

    if not 4 <= n_vertices < mesh.n_vertices:
        raise ValueError(f"n_vertices must be in 4..{mesh.n_vertices - 1}, got {n_vertices}")
    V = np.array(mesh.V)            # writable copies: fast_simplification rejects read-only arrays
    F = np.array(mesh.F)
    if seed is not None:
        F = F[np.random.default_rng(seed).permutation(len(F))]
    n_boundary = sum(len(loop) for loop in mesh.boundary_loops)
    chi = mesh.n_vertices - len(mesh.edges) + mesh.n_faces
    faces = 2 * n_vertices - 2 * chi - round(n_boundary * np.sqrt(n_vertices / mesh.n_vertices))
    for _ in range(4):
        faces = int(np.clip(faces, 1, mesh.n_faces))
        P, T, collapses = fast_simplification.simplify(V, F, target_count=faces,
                                                       return_collapses=True)
        if abs(len(P) - n_vertices) <= 0.01 * n_vertices:
            break
        faces += 2 * (n_vertices - len(P))
    _, T_replayed, fine_to_coarse = fast_simplification.replay_simplification(V, F, collapses)
    if not np.array_equal(T, T_replayed):
        raise RuntimeError("fast_simplification's replay does not reproduce its decimation; the "
                           "vertex map cannot be trusted (fast_simplification version changed?)")
    renumber = np.full(len(P), -1, np.int64)      # drop the vertices no face uses
    P, T, kept = compact(P, T)
    renumber[kept] = np.arange(len(kept))
    fine_to_coarse = renumber[fine_to_coarse]
    survivors = np.setdiff1d(np.arange(mesh.n_vertices), collapses[:, 1])
    vertex_map = np.full(len(P), -1, np.int64)
    vertex_map[fine_to_coarse[survivors]] = survivors
    what = f"decimated: fast_simplification to {len(P)} vertices (asked {n_vertices}), seed {seed}"
    try:
        coarse = Mesh(P, T, name=f"{mesh.name}-decimated{len(P)}")
    except MeshError as exc:
        raise MeshError(f"{mesh.name}: fast_simplification's decimation to {n_vertices} vertices "
                        f"(seed {seed}) is not a valid mesh: {exc}; try another seed or "
                        "target") from exc
    return Variant(coarse, vertex_map, what, fine_to_coarse=fine_to_coarse)


def first_valid_decimation(mesh: Mesh, n_vertices: int, seeds) -> Variant:
    """:func:`decimated` with the first of ``seeds`` whose result is a valid mesh.

    fast_simplification sometimes leaves two faces on the same corners; another face order (seed)
    gives another decimation. The seed used is in the variant's description.

    Raises
    ------
    MeshError
        If no seed gives a valid mesh (the message has the last reason).
    """
    errors = []
    for seed in seeds:
        try:
            return decimated(mesh, n_vertices, seed=seed)
        except MeshError as exc:
            errors.append(str(exc))
    raise MeshError(f"{mesh.name}: no decimation to {n_vertices} vertices is a valid mesh (seeds "
                    f"{list(seeds)}): {errors[-1] if errors else 'no seed given'}")


def subdivided(mesh: Mesh, n_vertices_at_least: int, *, scheme: str = "midpoint") -> Variant:
    """Uniform subdivision (pymeshlab) repeated until the mesh has at least
    ``n_vertices_at_least`` vertices; each round splits every triangle into four, adding one vertex
    per edge.

    Parameters
    ----------
    mesh : Mesh
    n_vertices_at_least : int
    scheme : "midpoint" or "butterfly"
        "midpoint": the new vertices are the edge midpoints, so the surface, hence the area, is
        unchanged (but every new vertex is collinear with an edge, which quadric decimation of the
        result turns into zero-area faces); "butterfly": the interpolating butterfly scheme (Dyn
        et al. 1990) places them on a smooth surface through the original vertices.

    Returns
    -------
    Variant
        pymeshlab keeps the original vertices first, in their order and at their positions
        (checked), so ``vertex_map`` is ``0..n-1`` followed by -1 for the new vertices.
    """
    if scheme not in ("midpoint", "butterfly"):
        raise ValueError(f"unknown subdivision scheme {scheme!r}; choose 'midpoint' or 'butterfly'")
    ms = meshlab.meshset(mesh.V, mesh.F)
    rounds = 0
    while ms.current_mesh().vertex_number() < n_vertices_at_least:
        # threshold 0: every edge is longer than it, so every edge is split
        meshlab.apply(ms, f"meshing_surface_subdivision_{scheme}", iterations=1,
                      threshold=meshlab.absolute(0), selected=False)
        rounds += 1
    out = ms.current_mesh()
    V, F = out.vertex_matrix(), out.face_matrix()
    n = mesh.n_vertices
    if not np.array_equal(V[:n], mesh.V):
        raise RuntimeError(f"pymeshlab's {scheme} subdivision moved or reordered the original "
                           "vertices; the vertex map would be wrong")
    vertex_map = np.concatenate([np.arange(n), np.full(len(V) - n, -1)])
    try:
        fine = Mesh(V, F, name=f"{mesh.name}-subdivided{len(V)}")
    except MeshError as exc:
        raise MeshError(f"{mesh.name}: {rounds} rounds of {scheme} subdivision (to at least "
                        f"{n_vertices_at_least} vertices) give an invalid mesh: {exc}") from exc
    return Variant(fine, vertex_map,
                   f"subdivided: {rounds} rounds of {scheme} subdivision to {len(V)} vertices")


def remeshed(mesh: Mesh, n_vertices: int | None = None, *, target_edge: float | None = None,
             iterations: int = 5, feature_deg: float = 180.0,
             max_surface_distance: float | None = 1.0) -> Variant:
    """Isotropic explicit remeshing (pymeshlab ``meshing_isotropic_explicit_remeshing``): the same
    surface tessellated by near-equilateral triangles, to about ``n_vertices`` vertices or to edge
    length ``target_edge``.

    Unlike quadric decimation, which leaves slivers (the bunny brought to 53K vertices through a
    decimation kept faces of 0.2 % to 0.8 % of the mean area; remeshed, the smallest is 46 %),
    the triangles stay well shaped at every size.

    Parameters
    ----------
    mesh : Mesh
    n_vertices : int, optional
        Size wanted: the edge length starts at ``sqrt(2 A / (sqrt(3) n))`` (equilateral triangles,
        two faces per vertex) and is corrected by the size obtained (the count is not smooth in
        the edge length: a few % of noise), up to 6 remeshings, until the result is within 1 % of
        ``n_vertices`` (else the closest is kept).
    target_edge : float, optional
        Edge length in the units of the positions (instead of ``n_vertices``).
    iterations : int
        pymeshlab's remeshing iterations.
    feature_deg : float
        Dihedral angle (degrees) above which an edge is kept as a crease. 180 keeps none, which is
        what a smooth scan needs: at pymeshlab's default of 30 the human's creases keep their short
        edges, and B_t solves on its poses fail their certificate.
    max_surface_distance : float or None
        Each step of the remeshing stays within this percentage of the bounding-box diagonal from
        the surface (pymeshlab's default, 1); None: unchecked (on the cow, 2 of the 6 remeshings
        towards 1,600 vertices then leave an edge on four faces).

    Returns
    -------
    Variant
        ``vertex_map`` is None (no vertex is kept: use :func:`transfer` by closest point).

    Raises
    ------
    ValueError
        Unless exactly one of ``n_vertices`` (>= 4) and ``target_edge`` (> 0) is given.
    MeshError
        If no remeshing tried is a valid mesh (pymeshlab can leave an edge on four faces): the
        message names the mesh, the parameters and the edge lengths tried. A remeshing that is
        not valid is never returned; with ``n_vertices`` the search goes on past it, with
        ``target_edge`` the edge lengths 1 %, 2 % and 3 % longer are tried, in this order.
    """
    if (n_vertices is None) == (target_edge is None):
        raise ValueError("give exactly one of n_vertices and target_edge")
    if n_vertices is not None and n_vertices < 4:
        raise ValueError(f"a mesh needs at least 4 vertices, asked {n_vertices}")
    if target_edge is not None and not target_edge > 0:
        raise ValueError(f"target_edge must be > 0, got {target_edge}")

    tried = []                                      # (edge, vertices, reason or None)

    def remesh(edge: float) -> Mesh | None:
        V, F = meshlab.remesh_isotropic(mesh.V, mesh.F, edge, iterations=iterations,
                                        feature_deg=feature_deg,
                                        max_surface_distance=max_surface_distance)
        V, F, _ = compact(V, F)
        try:
            result = Mesh(V, F, name=f"{mesh.name}-remeshed{len(V)}")
        except MeshError as exc:
            tried.append((edge, len(V), str(exc)))
            return None
        tried.append((edge, len(V), None))
        return result

    best, best_edge = None, None
    if target_edge is not None:
        for edge in float(target_edge) * np.array([1.0, 1.01, 1.02, 1.03]):
            best, best_edge = remesh(edge), edge
            if best is not None:
                break
    else:
        edge = np.sqrt(2 * mesh.area / (np.sqrt(3) * n_vertices))
        for _ in range(6):
            result = remesh(edge)
            if result is not None and (best is None or abs(result.n_vertices - n_vertices)
                                       < abs(best.n_vertices - n_vertices)):
                best, best_edge = result, edge
            if best is not None and abs(best.n_vertices - n_vertices) <= 0.01 * n_vertices:
                break
            edge *= np.sqrt(tried[-1][1] / n_vertices)
    if best is None:
        asked = (f"{n_vertices} vertices" if n_vertices is not None
                 else f"edge length {target_edge:.6g}")
        raise MeshError(f"{mesh.name}: no isotropic remeshing to {asked} ({iterations} iterations, "
                        f"creases above {feature_deg:g} degrees) is a valid mesh; edge lengths "
                        f"tried {[round(e, 6) for e, _, _ in tried]}; the last: {tried[-1][2]}")
    invalid = sum(reason is not None for _, _, reason in tried)
    note = f" ({invalid} of {len(tried)} remeshings tried were not valid meshes)" if invalid else ""
    return Variant(best, None, f"remeshed: isotropic remeshing ({iterations} iterations) to edge "
                               f"length {best_edge:.4g}, {best.n_vertices} vertices{note}")


def plane_cut(mesh: Mesh, normal, offset: float, *, keep: str = "positive", remesh: bool = False,
              target_edge: float | None = None) -> Variant:
    """The part of the mesh on one side of the plane ``normal . x = offset`` (pymeshlab).

    pymeshlab's ``generate_polyline_from_planar_section`` splits the faces crossing the plane
    and adds the section polyline and one mesh per side to the MeshSet; the side is chosen here
    by the sign of ``normal . x - offset`` on its vertices (pymeshlab labels the positive side
    ``_under``). Optionally the part is remeshed with ``meshing_isotropic_explicit_remeshing``,
    as in the paper.

    Parameters
    ----------
    mesh : Mesh
    normal : (3,) array_like
        Plane normal (any length; the plane is ``normal . x = offset`` as given).
    offset : float
    keep : "positive" or "negative"
        The side ``normal . x >= offset`` or ``<= offset``.
    remesh : bool
        Remesh the part (:func:`remeshed`, 10 iterations, creases above 30 degrees kept) to edge
        length ``target_edge`` (default ``mesh.mean_edge_length``; units of the positions).

    Returns
    -------
    Variant
        Unremeshed: ``vertex_map[j]`` is the original vertex at the same position (found through
        an index carried in the texture coordinates and checked by exact position, so coincident
        vertices stay apart), -1 for the new vertices on the plane. Original vertices within
        pymeshlab's snapping distance of the plane (about 1e-9 seen) are kept on both sides.
        Remeshed: ``vertex_map`` is None.

    Raises
    ------
    ValueError
        If no part of the mesh lies on the ``keep`` side.
    """
    if keep not in ("positive", "negative"):
        raise ValueError(f"keep must be 'positive' or 'negative', got {keep!r}")
    normal = np.asarray(normal, dtype=np.float64)
    length = np.linalg.norm(normal)
    n, d = normal / length, offset / length
    sign = 1.0 if keep == "positive" else -1.0
    index = np.arange(mesh.n_vertices)
    # the vertex index, as two float32-exact texture coordinates (vertex quality is overwritten)
    tex = np.stack([index % 4096, index // 4096], axis=1).astype(np.float64)
    ms = meshlab.meshset(mesh.V, mesh.F, v_tex_coords_matrix=tex)
    meshlab.apply(ms, "generate_polyline_from_planar_section", planeaxis="Custom Axis",
                  customaxis=n, planeoffset=d, relativeto="Origin", createsectionsurface=False,
                  splitsurfacewithsection=True)
    sides = [i for i in range(1, ms.mesh_number()) if ms.mesh(i).face_number() > 0]
    scores = [sign * float(np.mean(ms.mesh(i).vertex_matrix() @ n - d)) for i in sides]
    plane = f"{np.round(n, 4).tolist()} . x = {d:.6g}"
    if not sides or max(scores) < 0:
        raise ValueError(f"{mesh.name}: no part of the mesh lies on the {keep} side of the plane "
                         f"{plane}")
    layer = sides[int(np.argmax(scores))]
    part = ms.mesh(layer)
    V, F, kept = compact(part.vertex_matrix(), part.face_matrix())
    tolerance = 1e-6 * np.linalg.norm(np.ptp(mesh.V, axis=0))
    if np.any(sign * (V @ n - d) < -tolerance):
        raise RuntimeError(f"pymeshlab's {keep} part of the cut by {plane} has vertices on the "
                           "other side")
    what = f"plane_cut: {keep} side of {plane}"
    try:
        cut = Mesh(V, F, name=f"{mesh.name}-cut")
    except MeshError as exc:
        raise MeshError(f"{mesh.name}: the {keep} side of the plane cut by {plane} is not a valid "
                        f"mesh: {exc}; move the plane") from exc
    if not remesh:
        uv = part.vertex_tex_coord_matrix()[kept]    # arbitrary (even nan) on new vertices
        code = uv[:, 0] + 4096 * uv[:, 1]
        valid = np.isfinite(code) & (code >= 0) & (code < mesh.n_vertices)
        origin = np.rint(np.where(valid, code, -1)).astype(np.int64)
        valid[valid] = (mesh.V[origin[valid]] == V[valid]).all(axis=1)
        return Variant(cut, np.where(valid, origin, -1), what)
    target_edge = mesh.mean_edge_length if target_edge is None else float(target_edge)
    # pymeshlab's defaults: 10 iterations, creases kept above 30 degrees
    fine = remeshed(cut, target_edge=target_edge, iterations=10, feature_deg=30.0)
    return Variant(Mesh(fine.mesh.V, fine.mesh.F, name=f"{mesh.name}-cut-remeshed"), None,
                   f"{what}, {fine.description}")


def submesh_around(mesh: Mesh, vertices, rings: int) -> Variant:
    """The faces touching the ``rings``-ring of ``vertices``, sharing the original's vertices.

    With ``vertices`` a kernel's support and ``rings = 2`` this is the exact partial model of
    C5: every Laplacian entry and vertex area the kernel's objective reads is the original's.

    Parameters
    ----------
    mesh : Mesh
    vertices : (k,) int array_like or (n,) bool mask
    rings : int >= 0
    """
    vertices = np.asarray(vertices)
    if vertices.dtype == bool:
        vertices = np.flatnonzero(vertices)
    part, vertex_map = mesh.submesh(np.isin(mesh.F, mesh.ring(vertices, rings)).any(axis=1))
    return Variant(part, vertex_map,
                   f"submesh_around: faces touching the {rings}-ring of {len(vertices)} vertices")


# ---- transfer between a mesh and its variant --------------------------------------------------

def closest_points(mesh: Mesh, points, *, k_max: int = 64) -> tuple[np.ndarray, np.ndarray,
                                                                       np.ndarray]:
    """The closest point of the surface ``mesh`` to each of ``points``.

    Candidate faces are the 8 nearest by centroid (cKDTree), projected onto exactly. A face
    outside them has its centroid at least the 8th distance ``c8`` away and every point of it
    within ``r`` of its centroid (``r`` the largest centroid-to-corner distance of the mesh), so
    the answer is exact when ``c8 - r`` exceeds the distance found; the other points are searched
    again among their ``k_max`` nearest faces. Exact, except for points still undecided then
    (far from the surface: beyond about the ``k_max``-th centroid distance minus ``r``), which
    get the best of their ``k_max`` nearest faces.

    Parameters
    ----------
    mesh : Mesh
    points : (p, 3) array_like
    k_max : int
        Candidates in the second search.

    Returns
    -------
    faces : (p,) int64
        Face holding the closest point.
    bary : (p, 3) float64
        Its barycentric coordinates in that face (nonnegative, sum 1).
    distance : (p,) float64
        Distance from the point to the surface (units of the positions).
    """
    points = np.asarray(points, dtype=np.float64)
    corners = mesh.V[mesh.F]                                 # (m, 3, 3)
    centroids = corners.mean(axis=1)
    reach = np.linalg.norm(corners - centroids[:, None], axis=2).max()
    tree = cKDTree(centroids)
    p, m = len(points), mesh.n_faces
    faces = np.zeros(p, np.int64)
    bary = np.zeros((p, 3))
    distance = np.full(p, np.inf)
    chunk = 4096                                             # bounds the (chunk, k, 3, 3) arrays
    for start in range(0, p, chunk):
        pending = np.arange(start, min(start + chunk, p))
        for k in (min(8, m), min(k_max, m)):
            dc, candidates = tree.query(points[pending], k=k)
            dc, candidates = dc.reshape(len(pending), k), candidates.reshape(len(pending), k)
            x = points[pending, None, :]
            b = _closest_on_triangles(x, *np.moveaxis(corners[candidates], 2, 0))
            q = np.einsum("pkc,pkcd->pkd", b, corners[candidates])
            dist = np.linalg.norm(q - x, axis=2)
            best = np.argmin(dist, axis=1)
            rows = np.arange(len(pending))
            faces[pending] = candidates[rows, best]
            bary[pending] = b[rows, best]
            distance[pending] = dist[rows, best]
            pending = pending[(dc[:, -1] - reach < distance[pending]) & (k < m)]
            if not pending.size:
                break
    return faces, bary, distance


def _closest_on_triangles(p, a, b, c) -> np.ndarray:
    """Barycentric coordinates (..., 3) of the point of triangle abc closest to p, all (..., 3).

    Ericson, Real-Time Collision Detection (2005), 5.1.5: tests the Voronoi regions of the
    vertices, then of the edges, else the interior; the first region that holds p wins.
    """
    def dot(u, v):
        return np.einsum("...i,...i->...", u, v)

    ab, ac, ap, bp, cp = b - a, c - a, p - a, p - b, p - c
    d1, d2, d3 = dot(ab, ap), dot(ac, ap), dot(ab, bp)
    d4, d5, d6 = dot(ac, bp), dot(ab, cp), dot(ac, cp)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
    with np.errstate(divide="ignore", invalid="ignore"):
        v_ab = d1 / (d1 - d3)
        w_ac = d2 / (d2 - d6)
        w_bc = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        v_in, w_in = vb / (va + vb + vc), vc / (va + vb + vc)
    one, zero = np.ones_like(d1), np.zeros_like(d1)
    regions = [
        ((d1 <= 0) & (d2 <= 0), (one, zero, zero)),
        ((d3 >= 0) & (d4 <= d3), (zero, one, zero)),
        ((vc <= 0) & (d1 >= 0) & (d3 <= 0), (1 - v_ab, v_ab, zero)),
        ((d6 >= 0) & (d5 <= d6), (zero, zero, one)),
        ((vb <= 0) & (d2 >= 0) & (d6 <= 0), (1 - w_ac, zero, w_ac)),
        ((va <= 0) & (d4 - d3 >= 0) & (d5 - d6 >= 0), (zero, 1 - w_bc, w_bc)),
    ]
    result = np.stack([1 - v_in - w_in, v_in, w_in], axis=-1)
    for mask, coords in reversed(regions):      # the first region listed takes precedence
        result = np.where(mask[..., None], np.stack(coords, axis=-1), result)
    return result


def transfer(values, source: Mesh, target: Mesh, *, vertex_map=None) -> np.ndarray:
    """A per-vertex function of ``source`` carried to the vertices of ``target``.

    Through ``vertex_map`` where it names a source vertex, else by the closest point of the
    source surface (:func:`closest_points`) and barycentric interpolation, which reproduces any
    function linear in the positions at target vertices lying on the source surface.

    Parameters
    ----------
    values : (n_source,) or (n_source, c) array_like
    source, target : Mesh
    vertex_map : (n_target,) int array_like, optional
        ``vertex_map[j]`` is the source vertex matching target vertex ``j``, -1 for none: a
        variant's ``vertex_map`` from the original to the variant, ``variant.inverse_map(n)``
        from the variant to the original.

    Returns
    -------
    (n_target,) or (n_target, c) float64
    """
    values = np.asarray(values, dtype=np.float64)
    if len(values) != source.n_vertices:
        raise ValueError(f"values has {len(values)} rows, the source mesh {source.n_vertices} "
                         "vertices")
    out = np.empty((target.n_vertices, *values.shape[1:]))
    todo = np.ones(target.n_vertices, bool)
    if vertex_map is not None:
        vertex_map = np.asarray(vertex_map, dtype=np.int64)
        if vertex_map.shape != (target.n_vertices,):
            raise ValueError(f"vertex_map must have shape ({target.n_vertices},), got "
                             f"{vertex_map.shape}")
        todo = vertex_map < 0
        out[~todo] = values[vertex_map[~todo]]
    if todo.any():
        faces, bary, _ = closest_points(source, target.V[todo])
        out[todo] = np.einsum("pc,pc...->p...", bary, values[source.F[faces]])
    return out


def match_vertex(y: int, source: Mesh, target: Mesh, vertex_map=None) -> int:
    """The vertex of ``target`` matching vertex ``y`` of ``source``.

    The target vertex that ``vertex_map`` (as in :func:`transfer`: target to source) sends to
    ``y`` if there is one, else the target vertex nearest to ``source.V[y]``.
    """
    if vertex_map is not None:
        hits = np.flatnonzero(np.asarray(vertex_map) == y)
        if hits.size:
            return int(hits[0])
    return int(np.argmin(((target.V - source.V[y]) ** 2).sum(axis=1)))


def compare_variant(original: Mesh, f, variant: Variant, g, *, on: str = "original",
                    by: str = "vertex map", support_tol: float = 1e-7) -> dict:
    """:func:`compare` a function ``f`` on ``original`` with ``g`` on ``variant.mesh``.

    Parameters
    ----------
    original : Mesh
    f : (n_original,) array_like
    variant : Variant
        Made from ``original``.
    g : (n_variant,) array_like
    on : "original" or "variant"
        The mesh the two are compared on (its vertex areas weigh the measures); the other
        function is carried to it with :func:`transfer`.
    by : "vertex map" or "closest point"
        How it is carried: through ``variant.vertex_map`` (vertices without a match, and every
        vertex when the map is None, by closest point) or by closest point and barycentric
        interpolation only (a decimation's surviving vertices have moved).
    support_tol : float
        See :func:`compare`.

    Returns
    -------
    dict
        The measures of :func:`compare` and ``transfer``, e.g. "variant -> original by vertex
        map".
    """
    if on not in ("original", "variant"):
        raise ValueError(f"on must be 'original' or 'variant', got {on!r}")
    if by not in ("vertex map", "closest point"):
        raise ValueError(f"by must be 'vertex map' or 'closest point', got {by!r}")
    mapped = by == "vertex map" and variant.vertex_map is not None
    if on == "variant":
        a = transfer(f, original, variant.mesh,
                     vertex_map=variant.vertex_map if mapped else None)
        b, w = g, variant.mesh.vertex_areas
    else:
        a = f
        b = transfer(g, variant.mesh, original,
                     vertex_map=variant.inverse_map(original.n_vertices) if mapped else None)
        w = original.vertex_areas
    source, target = ("original", "variant") if on == "variant" else ("variant", "original")
    return compare(a, b, w, support_tol=support_tol) | {
        "transfer": f"{source} -> {target} by {'vertex map' if mapped else 'closest point'}"}


def compare(a, b, w, *, support_tol: float = 1e-7) -> dict:
    """Differences between two kernels on the same mesh (both 1 at their centre).

    Parameters
    ----------
    a, b : (n,) array_like
        Kernel values, e.g. the original kernel and the variant's kernel transferred to the
        original mesh.
    w : (n,) array_like
        Vertex areas of that mesh (``mesh.vertex_areas``).
    support_tol : float
        ``|f| > support_tol`` is the support. 1e-7 (the solver-precision threshold of
        :attr:`msk.Kernel.support`) suits kernels compared vertex for vertex; a kernel
        transferred from a remeshed variant is interpolated, which smears values across the
        support border, so use a looser threshold such as 1e-3 there.

    Returns
    -------
    dict
        ``max_abs``: max |a - b|; ``rms``: sqrt(sum w (a - b)^2 / sum w); ``rms_support``: the
        same sum over the union of the supports only (a local kernel's RMS over the whole mesh
        shrinks with the area outside it; this one does not; 0.0 if both are empty); ``iou``:
        area of the intersection of the supports over the area of their union (1.0 if both are
        empty);
        ``correlation``: area-weighted Pearson correlation (nan if a kernel is constant).
    """
    a, b, w = (np.asarray(v, dtype=np.float64) for v in (a, b, w))
    diff = a - b
    sa, sb = np.abs(a) > support_tol, np.abs(b) > support_tol
    union = w[sa | sb].sum()
    da, db = a - w @ a / w.sum(), b - w @ b / w.sum()
    with np.errstate(divide="ignore", invalid="ignore"):
        correlation = (w @ (da * db)) / np.sqrt((w @ da**2) * (w @ db**2))
    both = sa | sb
    return {"max_abs": float(np.abs(diff).max()),
            "rms": float(np.sqrt(w @ diff**2 / w.sum())),
            "rms_support": float(np.sqrt(w[both] @ diff[both]**2 / union)) if union > 0 else 0.0,
            "iou": float(w[sa & sb].sum() / union) if union > 0 else 1.0,
            "correlation": float(correlation)}

"""Mesh variants for the robustness experiments (Figure 5; claims C5, C6, C8), and the tools to
compare a kernel on a mesh with the kernel on its variant.

Every variant function returns a :class:`Variant`: the new mesh, a vertex correspondence with the
original and a description. Random variants take a ``seed`` and are deterministic given it. A
variant's mesh carries the original's Laplacian kind (see :class:`msk.Mesh`).

- same connectivity (``vertex_map`` is the identity): :func:`noisy`, :func:`rigid`,
  :func:`scaled`, :func:`bent`, :func:`human_pose`;
- new connectivity: :func:`decimated` (fast_simplification), :func:`subdivided` (pymeshlab,
  midpoint or butterfly), :func:`remeshed` (pymeshlab isotropic remeshing, to a size or an edge
  length), :func:`plane_cut` (pymeshlab planar section, optionally remeshed),
  :func:`submesh_around` (the exact vertex-sharing part).

Functions move between a mesh and its variant with :func:`msk.transfer.transfer`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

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
    moved = Mesh(V, mesh.F, name=f"{mesh.name}-{kind}", laplacian=mesh.laplacian_kind)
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
        coarse = Mesh(P, T, name=f"{mesh.name}-decimated{len(P)}", laplacian=mesh.laplacian_kind)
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
        fine = Mesh(V, F, name=f"{mesh.name}-subdivided{len(V)}", laplacian=mesh.laplacian_kind)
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
            result = Mesh(V, F, name=f"{mesh.name}-remeshed{len(V)}", laplacian=mesh.laplacian_kind)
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
        cut = Mesh(V, F, name=f"{mesh.name}-cut", laplacian=mesh.laplacian_kind)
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
    return Variant(Mesh(fine.mesh.V, fine.mesh.F, name=f"{mesh.name}-cut-remeshed",
                        laplacian=mesh.laplacian_kind), None, f"{what}, {fine.description}")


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

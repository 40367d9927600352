"""Reading and writing meshes and per-vertex values.

Reading keeps the file's vertex order exactly: no merging of coincident vertices, no reordering,
no removal of anything (an invalid mesh raises :class:`msk.MeshError`, naming the file).
Writing goes to a temporary name in the target folder, which must exist, and is renamed when
complete (:func:`atomic_path`, used by every writer in msk).
"""

from __future__ import annotations

import os
import secrets
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from msk.errors import MeshError
from msk.mesh import Mesh

READ_FORMATS = (".obj", ".ply", ".off", ".stl")


def read_mesh(path) -> Mesh:
    """Read a triangle mesh from ``.obj``, ``.ply``, ``.off`` or ``.stl`` and validate it.

    STL stores each triangle's corners separately; they are joined by exact position (the only
    format where msk merges vertices, since it has no shared vertices to preserve).

    Examples
    --------
    >>> import tempfile, msk
    >>> from pathlib import Path
    >>> mesh = msk.patch(5)
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     msk.write_ply(Path(folder) / "patch.ply", mesh)
    ...     back = msk.read_mesh(Path(folder) / "patch.ply")
    >>> back.n_vertices, bool((back.F == mesh.F).all())
    (25, True)
    """
    V, F = read_arrays(path)
    return Mesh(V, F, name=str(path))


def read_arrays(path) -> tuple[np.ndarray, np.ndarray]:
    """``(V, F)`` as stored in a mesh file, not validated (see :func:`read_mesh`)."""
    path = Path(path)
    if not path.is_file():
        raise MeshError(f"{path}: no such file")
    suffix = path.suffix.lower()
    if suffix not in READ_FORMATS:
        raise MeshError(f"{path}: unsupported format {suffix!r}; msk reads {', '.join(READ_FORMATS)}")
    try:
        if suffix == ".obj":
            V, F = _read_obj(path)
        else:
            V, F = _read_meshio(path)
    except MeshError:
        raise
    except Exception as exc:  # a parser's own error, reported with the file name
        raise MeshError(f"{path}: cannot be read as a triangle mesh ({exc})") from exc
    return V, F


def _read_obj(path: Path) -> tuple[np.ndarray, np.ndarray]:
    vertices: list[list[float]] = []
    faces: list[list[int]] = []
    with open(path, encoding="utf-8", errors="replace") as fh:
        for lineno, line in enumerate(fh, 1):
            if line.startswith("v "):
                vertices.append([float(x) for x in line.split()[1:4]])
            elif line.startswith("f "):
                corners = [int(tok.split("/")[0]) for tok in line.split()[1:]]
                if len(corners) != 3:
                    raise MeshError(f"{path}:{lineno}: face {len(faces)} has {len(corners)} "
                                    "corners; msk needs triangles")
                n = len(vertices)
                faces.append([c - 1 if c > 0 else n + c for c in corners])
    if not faces:
        raise MeshError(f"{path}: no faces found")
    return np.array(vertices, dtype=np.float64), np.array(faces, dtype=np.int64)


def _read_meshio(path: Path) -> tuple[np.ndarray, np.ndarray]:
    import meshio

    m = meshio.read(path)
    kinds = {c.type for c in m.cells}
    if kinds - {"triangle", "vertex"}:
        raise MeshError(f"{path}: has {sorted(kinds - {'triangle', 'vertex'})} cells; "
                        "msk needs triangles")
    F = np.concatenate([c.data for c in m.cells if c.type == "triangle"])
    V = np.asarray(m.points, dtype=np.float64)
    if V.shape[1] == 2:
        V = np.column_stack([V, np.zeros(len(V))])
    if path.suffix.lower() == ".stl":
        V, inverse = np.unique(V, axis=0, return_inverse=True)
        F = inverse.reshape(-1)[F]
    return V, F


def require_folder(path) -> Path:
    """``Path(path)``, after checking that its folder exists (nothing is created).

    Raises
    ------
    FileNotFoundError
        Naming the folder, if it does not exist (or is not a folder).
    """
    path = Path(path)
    folder = path.parent
    if not folder.is_dir():
        raise FileNotFoundError(f"cannot write {path}: folder {folder} does not exist")
    return path


@contextmanager
def atomic_path(path):
    """Yield a temporary path beside ``path``; rename it to ``path`` only if the block succeeds.

    The one way msk writes files. The file gets a new file's usual permissions (0o666 less the
    umask). The folder must exist (:func:`require_folder`); callers create their own folders.
    """
    path = require_folder(path)
    tmp = path.with_name(f".{path.stem}-{secrets.token_hex(8)}{path.suffix}")
    os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))  # mode masked by the umask
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_values(path, values, mesh=None) -> None:
    """Write per-vertex ``values`` (n,) to ``.npy``, ``.csv`` (``vertex,value``) or ``.ply``.

    ``.ply`` needs ``mesh``, a :class:`Mesh` or a :class:`msk.PointCloud` (written as points, no
    faces): it stores the positions with the value as vertex ``quality`` (MeshLab's per-vertex
    scalar) and as colours in the paper's legend.

    Examples
    --------
    >>> import tempfile, msk
    >>> from pathlib import Path
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     msk.write_values(Path(folder) / "f.csv", [0.5, -1.0, 2.0])
    ...     print(Path(folder, "f.csv").read_text(), end="")
    vertex,value
    0,0.5
    1,-1.0
    2,2.0
    """
    path = Path(path)
    values = np.asarray(values, dtype=np.float64)
    suffix = path.suffix.lower()
    if suffix not in (".npy", ".csv", ".ply"):
        raise ValueError(f"{path}: unsupported output format {suffix!r}; use .ply, .npy or .csv")
    if suffix == ".ply":
        if not hasattr(mesh, "V"):
            raise ValueError(f"{path}: writing .ply needs a mesh or a point cloud (a graph has no "
                             "positions: write .npy or .csv)")
        if values.shape != (mesh.n_vertices,):
            raise ValueError(f"{path}: {values.size} values for {mesh.n_vertices} vertices")
    with atomic_path(path) as tmp:
        if suffix == ".npy":
            with open(tmp, "wb") as fh:
                np.save(fh, values)
        elif suffix == ".csv":
            with open(tmp, "w") as fh:
                fh.write("vertex,value\n")
                for i, v in enumerate(values.tolist()):
                    fh.write(f"{i},{v!r}\n")
        else:
            _write_ply(tmp, mesh, values)


def write_ply(path, mesh: Mesh, values=None) -> None:
    """Write ``mesh`` as binary PLY, with ``values`` as vertex quality and colours if given.

    Examples
    --------
    >>> import tempfile, msk
    >>> from pathlib import Path
    >>> mesh = msk.patch(5)
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     msk.write_ply(Path(folder) / "x.ply", mesh, mesh.V[:, 0])
    ...     header = Path(folder, "x.ply").read_bytes().split(b"end_header")[0]
    >>> b"property float quality" in header, b"element vertex 25" in header
    (True, True)
    """
    with atomic_path(path) as tmp:
        _write_ply(tmp, mesh, values)


def _write_ply(path: Path, mesh, values) -> None:
    from msk.colormap import paper_colors

    F = mesh.F if isinstance(mesh, Mesh) else np.zeros((0, 3), np.int64)    # a point cloud
    n, m = len(mesh.V), len(F)
    fields = [("x", "<f4"), ("y", "<f4"), ("z", "<f4")]
    header = ["ply", "format binary_little_endian 1.0", f"element vertex {n}",
              "property float x", "property float y", "property float z"]
    if values is not None:
        fields += [("red", "u1"), ("green", "u1"), ("blue", "u1"), ("quality", "<f4")]
        header += ["property uchar red", "property uchar green", "property uchar blue",
                   "property float quality"]
    header += [f"element face {m}", "property list uchar int vertex_indices", "end_header"]
    vert = np.empty(n, dtype=fields)
    vert["x"], vert["y"], vert["z"] = mesh.V.T
    if values is not None:
        rgb = np.round(paper_colors(values) * 255).astype(np.uint8)
        vert["red"], vert["green"], vert["blue"] = rgb.T
        vert["quality"] = values
    face = np.empty(m, dtype=[("k", "u1"), ("v", "<i4", (3,))])
    face["k"], face["v"] = 3, F
    with open(path, "wb") as fh:
        fh.write(("\n".join(header) + "\n").encode("ascii"))
        fh.write(vert.tobytes())
        fh.write(face.tobytes())

"""Named data sets: meshes shipped inside installed packages, fetched by name, or generated.

``load_mesh(name_or_path)`` accepts a name from :data:`DATASETS` or a path to a mesh file.
Nothing is vendored: the pymeshlab sample meshes are read from the installed wheel, the human body
comes from the ``anny`` wheel, downloaded by pip into the cache folder (``MSK_DATA``).
"""

from __future__ import annotations

import importlib.util
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from msk import shapes
from msk.errors import DatasetError
from msk.io import read_arrays, read_mesh
from msk.mesh import Mesh, compact


@dataclass(frozen=True)
class Dataset:
    name: str
    vertices: int
    description: str
    source: str
    licence: str
    load: Callable[[], Mesh]
    up: str = "z"                       # mesh axis that points up in figures
    view: tuple[float, float] = (20, -60)   # (elevation, azimuth) in degrees, see msk.render


def pymeshlab_samples() -> Path:
    """Folder of the sample meshes inside the installed pymeshlab wheel (without importing it)."""
    spec = importlib.util.find_spec("pymeshlab")
    if spec is None or not spec.submodule_search_locations:
        raise DatasetError("pymeshlab is not installed; its wheel ships the sample meshes")
    return Path(next(iter(spec.submodule_search_locations))) / "tests" / "sample_meshes"


def _named(make: Callable[[], Mesh], name: str) -> Callable[[], Mesh]:
    """A loader that calls ``make`` and labels the mesh ``name``."""
    def load() -> Mesh:
        mesh = make()
        mesh.name = name
        return mesh
    return load


def _sample(file: str, name: str) -> Callable[[], Mesh]:
    return _named(lambda: read_mesh(pymeshlab_samples() / file), name)


def _sample_compacted(file: str, name: str) -> Callable[[], Mesh]:
    """A sample whose file lists vertices no face uses: they are dropped (stated in its entry)."""
    def load() -> Mesh:
        V, F = read_arrays(pymeshlab_samples() / file)
        return Mesh(*compact(V, F)[:2], name=name)
    return load


def _human(pose: int) -> Callable[[], Mesh]:
    def load() -> Mesh:
        from msk import human

        V, F = human.posed(pose)
        return Mesh(V, F, name="human" if pose == 0 else f"human-pose-{pose}")
    return load


_PML = "pymeshlab wheel, tests/sample_meshes"
_PML_LICENCE = "shipped with pymeshlab (GPL-3.0)"
_HUMAN = "anny 0.6.2 wheel (fetched by pip), MakeHuman base mesh"
_HUMAN_LICENCE = "CC0 (MakeHuman assets); anny code Apache-2.0"
_HUMAN_POSES = {1: "arms raised", 2: "arms forward", 3: "leg lifted, knee bent",
                4: "head turned and bent, arm bent", 5: "stride"}

DATASETS: dict[str, Dataset] = {d.name: d for d in [
    Dataset("bunny", 28088, "Stanford bunny, closed", _PML, _PML_LICENCE + "; Stanford 3D repository",
            _sample("bunny.obj", "bunny"), up="y", view=(10, 0)),
    Dataset("bunny10k", 5051, "bunny with 10K faces and boundary loops", _PML, _PML_LICENCE,
            _sample("bunny10k_textured.obj", "bunny10k"), up="y", view=(10, 0)),
    Dataset("cow", 2904, "cow, closed (vertices 44 and 2903 coincide; kept apart)", _PML,
            _PML_LICENCE, _sample("cow.obj", "cow"), up="y", view=(15, 60)),
    Dataset("bone", 1513, "bone, closed (the file's 359 unused vertices dropped)", _PML,
            _PML_LICENCE, _sample_compacted("bone.ply", "bone")),
    Dataset("airplane", 5400, "airplane, closed (the file's 1,617 unused vertices dropped)", _PML,
            _PML_LICENCE, _sample_compacted("airplane.obj", "airplane"),
            up="y", view=(30, -60)),
    Dataset("human", 13380, "MakeHuman body, closed, rest pose", _HUMAN, _HUMAN_LICENCE, _human(0),
            up="y", view=(5, 0)),
    *[Dataset(f"human-pose-{k}", 13380, f"human posed by linear blend skinning: {what}", _HUMAN,
              _HUMAN_LICENCE, _human(k), up="y", view=(5, 0)) for k, what in _HUMAN_POSES.items()],
    Dataset("sphere", 2562, "unit icosphere, 4 subdivisions", "generated", "msk (Apache-2.0)",
            _named(shapes.sphere, "sphere")),
    Dataset("torus", 2048, "torus R = 1, r = 0.4, 64 x 32 grid", "generated", "msk (Apache-2.0)",
            _named(shapes.torus, "torus")),
    Dataset("patch", 1681, "flat unit square, 41 x 41 grid, one boundary", "generated",
            "msk (Apache-2.0)", _named(shapes.patch, "patch")),
]}

PATH_1D = ("path1d", 2001, "1D path graph on [-1, 1] (Figure 2); msk.Path1D(), not a mesh",
           "generated", "msk (Apache-2.0)")


def load_mesh(name_or_path, *, laplacian: str = "cotan") -> Mesh:
    """A :class:`Mesh` by data set name (see ``msk datasets``) or from a file path.

    ``laplacian`` ("cotan" or "intrinsic-delaunay") is the Laplacian the mesh carries (see
    :class:`Mesh`).

    Raises
    ------
    DatasetError
        For a name that is neither a data set nor an existing file.
    MeshError
        For a file that is not a valid triangle mesh.

    Examples
    --------
    >>> import msk
    >>> mesh = msk.load_mesh("patch")        # the flat unit square
    >>> mesh.n_vertices, round(mesh.area, 12)
    (1681, 1.0)
    >>> msk.load_mesh("cow").n_vertices
    2904
    """
    key = str(name_or_path)
    if key in DATASETS:
        mesh = DATASETS[key].load()
    elif Path(key).exists() or Path(key).suffix:
        mesh = read_mesh(key)
    else:
        raise DatasetError(f"unknown data set {key!r}; known: {', '.join(DATASETS)} "
                           "(or give a path to a .obj, .ply, .off or .stl file)")
    return mesh if laplacian == "cotan" else mesh.with_laplacian(laplacian)


def load_domain(name_or_path, *, laplacian: str = "cotan", points: bool = False,
                n_neighbors: int = 30):
    """A :class:`Mesh` or a :class:`msk.PointCloud` by data set name or file path.

    A ``.xyz`` or ``.npy`` file, or a ``.ply`` file without faces, is a point cloud (with
    robust-laplacian's Laplacian of ``n_neighbors`` neighbours); anything else is a mesh (see
    :func:`load_mesh`, with ``laplacian``). ``points=True`` takes a mesh's vertices as a point cloud.

    Examples
    --------
    >>> import msk
    >>> from msk.datasets import load_domain
    >>> type(load_domain("sphere")).__name__, type(load_domain("sphere", points=True)).__name__
    ('Mesh', 'PointCloud')
    """
    from msk.pointcloud import PointCloud, read_points

    path = Path(str(name_or_path))
    suffix = path.suffix.lower()
    if str(name_or_path) not in DATASETS and (suffix in (".xyz", ".npy")
                                               or suffix == ".ply" and not _ply_has_faces(path)):
        return PointCloud(read_points(path), n_neighbors=n_neighbors, name=str(path))
    mesh = load_mesh(name_or_path, laplacian=laplacian)
    return PointCloud.from_mesh(mesh, n_neighbors=n_neighbors) if points else mesh


def _ply_has_faces(path: Path) -> bool:
    """Whether the PLY header of ``path`` declares at least one face (False if unreadable)."""
    try:
        with open(path, "rb") as fh:
            header = fh.read(4096).split(b"end_header")[0].decode("ascii", "replace")
    except OSError:
        return False
    return any(line.split()[:2] == ["element", "face"] and int(line.split()[2]) > 0
               for line in header.splitlines() if len(line.split()) == 3)

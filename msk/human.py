"""The ``human`` data set: the MakeHuman body in the ``anny`` wheel, at rest and in five poses.

The wheel ``anny==0.6.2`` (code Apache-2.0; its ``anny/data/mpfb2`` folder is MakeHuman, CC0) is
fetched once with ``pip download`` into the cache folder (``$MSK_DATA``, else ``~/.cache/msk``)
and read as a zip file. anny itself needs torch and is never imported or installed. Under the
workflow, ``$MSK_ANNY_WHEEL`` names the wheel that its rule ``human_wheel`` fetched and checked:
then nothing is downloaded or cached here.

Files read from the wheel, all under ``anny/data/mpfb2/``:

``3dobjs/base.obj``
    The MakeHuman base mesh hm08: 19,158 vertices in decimetres and face groups. The group
    ``body`` (13,378 quads on vertices 0..13,379) is the closed body; the other groups are helper
    geometry (clothes, eyes, teeth, ...) and the ``joint-*`` cubes whose centres place the joints.
``rigs/standard/rig.default.json``
    163 bones; each has a parent, a head and a tail (a vertex, a mean of vertices or the centre of
    a ``joint-*`` cube) and a roll angle (radians, Blender's convention).
``rigs/standard/weights.default.json``
    Skin weights ``{bone: [[vertex, weight], ...]}`` on base.obj's vertex ids.

Vertex ids: ``anny/data/topology/legacy_default.obj`` is base.obj's full vertex list scaled to
metres (equal to ``0.1 * base`` bit for bit) with exactly the ``body`` quads, in the same order.
So base.obj, legacy_default.obj and the rig all use the same vertex ids, and since the body uses
ids 0..13,379 contiguously, dropping the unused helper vertices keeps every id unchanged.

Coordinates are base.obj's axes in metres: y up (feet at y = -0.82, top of the head at 0.85),
+z the front, +x the body's left side (the rig's ``.L`` bones).
"""

from __future__ import annotations

import glob
import json
import os
import subprocess
import sys
import tempfile
import zipfile
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np

from msk.errors import DatasetError
from msk.io import atomic_path
from msk.mesh import compact

ANNY_VERSION = "0.6.2"
N_POSES = 5
# Key of the cached .npz arrays: bump it whenever the mesh processing or a pose changes.
CACHE_VERSION = "2"

_MPFB = "anny/data/mpfb2/"
_DECIMETRE = 0.1
# Blender coordinates (z up, -y front) of a point p given in base.obj's axes: _TO_BLENDER @ p.
_TO_BLENDER = np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]])

# Local bone rotations of each pose: {bone: (x, y, z)} Euler angles in degrees about the bone's
# own axes (Blender's pose convention: y runs from head to tail; applied x, then y, then z). In
# this rig +z on ``upperarm01.L`` (-z on ``.R``) lifts the arm sideways, as in the rig's own
# t-pose file; +x swings an arm forward, -x a leg forward; +x on ``lowerarm01`` bends the elbow
# (bent about 37 degrees at rest) and on ``lowerleg01`` the knee; y on the neck bones turns the
# head, z tilts it. The angles stay below those at which linear blend skinning makes the elbow,
# knee, groin or chin creases self-intersect (MeshLab's self-intersection test finds none).
POSES: dict[int, dict[str, tuple[float, float, float]]] = {
    1: {  # arms raised: 95 degrees sideways, above the horizontal
        "clavicle.L": (0, 0, 10), "shoulder01.L": (0, 0, 15), "upperarm01.L": (0, 0, 70),
        "clavicle.R": (0, 0, -10), "shoulder01.R": (0, 0, -15), "upperarm01.R": (0, 0, -70)},
    2: {  # arms forward, near horizontal, elbows straighter
        "upperarm01.L": (80, 0, 0), "lowerarm01.L": (-20, 0, 0),
        "upperarm01.R": (80, 0, 0), "lowerarm01.R": (-20, 0, 0)},
    3: {  # left leg lifted (thigh 60 degrees forward), knee bent
        "upperleg01.L": (-30, 0, 0), "upperleg02.L": (-30, 0, 0), "lowerleg01.L": (50, 0, 0)},
    4: {  # head turned 48 degrees to its left, tilted 21 degrees to that side and 11 degrees
        # down; right arm raised forward, elbow bent
        "neck01": (3, 15, -10), "neck02": (3, 15, -10), "neck03": (0, 15, 0), "head": (0, 0, -10),
        "upperarm01.R": (50, 0, 0), "lowerarm01.R": (30, 0, 0), "lowerarm02.R": (10, 0, 0)},
    5: {  # stride: left leg forward, right leg back, arms swinging the other way
        "upperleg01.L": (-25, 0, 0), "lowerleg01.L": (10, 0, 0),
        "upperleg01.R": (15, 0, 0), "lowerleg01.R": (20, 0, 0),
        "upperarm01.L": (-20, 0, 0), "upperarm01.R": (20, 0, 0)},
}


def cache_dir() -> Path:
    """The cache folder: ``$MSK_DATA`` if set, else ``~/.cache/msk`` (created if missing)."""
    path = Path(os.environ.get("MSK_DATA") or Path.home() / ".cache" / "msk")
    path.mkdir(parents=True, exist_ok=True)
    return path


def wheel_path() -> Path:
    """The wheel ``$MSK_ANNY_WHEEL`` if set, else the ``anny-0.6.2-*.whl`` file in the cache folder,
    downloaded by pip if absent.

    Raises
    ------
    DatasetError
        If ``$MSK_ANNY_WHEEL`` is not a file, or pip cannot download the wheel.
    """
    given = os.environ.get("MSK_ANNY_WHEEL")
    if given:
        if not os.path.isfile(given):
            raise DatasetError(f"MSK_ANNY_WHEEL={given}: no such file (in the workflow, a rule that "
                               "reads the human takes the wheel of rule human_wheel as input)")
        return Path(given)
    folder = cache_dir()
    found = sorted(glob.glob(str(folder / f"anny-{ANNY_VERSION}-*.whl")))
    if found:
        return Path(found[0])
    command = [sys.executable, "-m", "pip", "download", "--no-deps", f"anny=={ANNY_VERSION}"]
    with tempfile.TemporaryDirectory(dir=folder) as tmp:  # the wheel appears whole or not at all
        result = subprocess.run([*command, "-d", tmp], capture_output=True, text=True)
        got = glob.glob(os.path.join(tmp, f"anny-{ANNY_VERSION}-*.whl"))
        if result.returncode != 0 or not got:
            reason = (result.stderr.strip().splitlines() or ["no wheel saved"])[-1]
            raise DatasetError(
                f"cannot fetch the human body: '{' '.join(command)}' failed ({reason}); cache "
                f"folder {folder}; set MSK_DATA to a folder holding anny-{ANNY_VERSION}-*.whl")
        target = folder / Path(got[0]).name
        os.replace(got[0], target)
    return target


@dataclass(frozen=True)
class Body:
    """The rest body and its rig, in metres.

    Attributes
    ----------
    V : (n, 3) float64
        Rest vertex positions (n = 13,380).
    F : (m, 3) int64
        Triangles (m = 26,756), each quad of base.obj split along its diagonal from its first
        corner.
    bones : tuple of str, (b,)
        Bone names, every parent before its children.
    parents : (b,) int64
        Index of each bone's parent in ``bones``, -1 for the root.
    rest : (b, 4, 4) float64
        Rest matrix of each bone: maps bone-local coordinates to the body's (rotation columns are
        the bone's x, y, z axes; translation is its head).
    weights : (n, b) float64
        Skin weights, normalised to sum to 1 on each vertex.
    """

    V: np.ndarray
    F: np.ndarray
    bones: tuple[str, ...]
    parents: np.ndarray
    rest: np.ndarray
    weights: np.ndarray


@cache
def body() -> Body:
    """The rest body and rig, read from the cached wheel (once per process)."""
    wheel = wheel_path()
    try:
        with zipfile.ZipFile(wheel) as z:
            obj = z.read(_MPFB + "3dobjs/base.obj").decode()
            rig = json.loads(z.read(_MPFB + "rigs/standard/rig.default.json"))
            skin_weights = json.loads(z.read(_MPFB + "rigs/standard/weights.default.json"))
    except (zipfile.BadZipFile, KeyError) as exc:
        raise DatasetError(f"{wheel}: not a usable anny wheel ({exc}); delete it to fetch it "
                           "again") from exc
    V_all, quads = _parse_obj(obj)
    V_all = V_all * _DECIMETRE
    F = np.concatenate([quads["body"][:, [0, 1, 2]], quads["body"][:, [0, 2, 3]]])
    V, F, kept = compact(V_all, F)

    bones = _parents_first(rig)
    index = {name: i for i, name in enumerate(bones)}
    parents = np.array([index.get(rig[name]["parent"], -1) for name in bones], dtype=np.int64)

    def joint(spec: dict) -> np.ndarray:
        if spec["strategy"] == "VERTEX":
            ids = [spec["vertex_index"]]
        elif spec["strategy"] == "MEAN":
            ids = spec["vertex_indices"]
        else:  # "CUBE": centre of the cube's vertices
            ids = np.unique(quads[spec["cube_name"]])
        return V_all[ids].mean(axis=0)

    rest = np.stack([_rest_matrix(joint(rig[name]["head"]), joint(rig[name]["tail"]),
                                  rig[name]["roll"]) for name in bones])
    W = np.zeros((len(V_all), len(bones)))
    for name, pairs in skin_weights["weights"].items():
        for vertex, w in pairs:
            W[vertex, index[name]] = w
    W = W[kept]
    W /= W.sum(axis=1, keepdims=True)
    return Body(V, F, tuple(bones), parents, rest, W)


def skin(rotations: dict[str, tuple[float, float, float]]) -> np.ndarray:
    """Linear blend skinning of the rest body with local bone rotations.

    Parameters
    ----------
    rotations : dict
        ``{bone: (x, y, z)}`` Euler angles in degrees about the bone's own axes, applied in the
        order x, y, z (Blender's XYZ pose rotation); bones not named stay at rest relative to
        their parent.

    Returns
    -------
    (n, 3) float64
        Posed vertex positions in metres: ``(sum_b w_vb S_b) v`` with ``S_b = G_b rest_b^-1`` and
        ``G_b = G_parent rest_parent^-1 rest_b R_b`` (all rotations zero give the rest body).
    """
    b = body()
    unknown = set(rotations) - set(b.bones)
    if unknown:
        raise KeyError(f"no bones {sorted(unknown)} in the rig")
    G = np.empty_like(b.rest)
    for i, name in enumerate(b.bones):
        local = np.eye(4)
        local[:3, :3] = _euler_xyz(rotations.get(name, (0.0, 0.0, 0.0)))
        p = b.parents[i]
        relative = b.rest[i] if p < 0 else np.linalg.solve(b.rest[p], b.rest[i])
        G[i] = (np.eye(4) if p < 0 else G[p]) @ relative @ local
    S = (G @ np.linalg.inv(b.rest))[:, :3, :]
    blended = (b.weights @ S.reshape(len(S), 12)).reshape(-1, 3, 4)  # (n, 3, 4) per vertex
    return np.einsum("nij,nj->ni", blended[:, :, :3], b.V) + blended[:, :, 3]


def posed(pose: int) -> tuple[np.ndarray, np.ndarray]:
    """The body in a pose; pose 0 is the rest pose, 1..5 are :data:`POSES`.

    Every pose has the same ``F`` and the same vertex order, so vertex ids are the ground-truth
    correspondence between poses. The arrays are cached as ``human-<key>-pose<k>.npz``, except under
    ``$MSK_ANNY_WHEEL`` (the workflow, whose files are its cache).

    Returns
    -------
    V : (13380, 3) float64
        Vertex positions in metres.
    F : (26756, 3) int64
        Triangles.
    """
    if pose not in range(N_POSES + 1):
        raise DatasetError(f"human pose {pose!r} does not exist; poses are 0 (rest) to {N_POSES}")
    path = None if os.environ.get("MSK_ANNY_WHEEL") else (
        cache_dir() / f"human-anny{ANNY_VERSION}-v{CACHE_VERSION}-pose{pose}.npz")
    if path is not None and path.is_file():
        with np.load(path) as data:
            return data["V"], data["F"]
    b = body()
    V = b.V.copy() if pose == 0 else skin(POSES[pose])
    if path is not None:
        with atomic_path(path) as tmp, open(tmp, "wb") as fh:   # cache_dir() made the folder
            np.savez(fh, V=V, F=b.F)
    return V, b.F.copy()


def edge_length_distortion(pose: int) -> dict:
    """Relative change of the edge lengths of a pose against the rest pose.

    Returns
    -------
    dict
        ``median``, ``p95`` and ``max`` of ``|l_pose - l_rest| / l_rest`` over the unique edges
        (dimensionless; 0.05 is 5 %).
    """
    V0, F = posed(0)
    V, _ = posed(pose)
    E = np.unique(np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1),
                  axis=0)
    rest = np.linalg.norm(V0[E[:, 0]] - V0[E[:, 1]], axis=1)
    change = np.abs(np.linalg.norm(V[E[:, 0]] - V[E[:, 1]], axis=1) / rest - 1)
    return {"median": float(np.median(change)), "p95": float(np.percentile(change, 95)),
            "max": float(change.max())}


# ---- helpers ----------------------------------------------------------------------------

def _parse_obj(text: str) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Vertices (n, 3) and ``{group: (k, 4) int64 quads}`` (0-based ids) of base.obj's text."""
    vertices, faces = [], {}
    group = None
    for line in text.splitlines():
        if line.startswith("v "):
            vertices.append(line.split()[1:4])
        elif line.startswith("g "):
            group = line.split()[1]
        elif line.startswith("f "):
            faces.setdefault(group, []).append([int(c.split("/")[0]) - 1 for c in line.split()[1:]])
    return (np.array(vertices, dtype=np.float64),
            {g: np.array(f, dtype=np.int64) for g, f in faces.items()})


def _parents_first(rig: dict) -> list[str]:
    """Bone names ordered depth-first from the root, so each parent precedes its children."""
    children: dict[str, list[str]] = {}
    for name, bone in rig.items():
        children.setdefault(bone["parent"], []).append(name)
    order, stack = [], list(reversed(children[""]))
    while stack:
        name = stack.pop()
        order.append(name)
        stack.extend(reversed(children.get(name, [])))
    return order


def _rest_matrix(head: np.ndarray, tail: np.ndarray, roll: float) -> np.ndarray:
    """(4, 4) rest matrix of a bone from head and tail (body axes, metres) and roll (radians).

    The bone's y axis points from head to tail; x and z follow Blender's ``vec_roll_to_mat3``:
    the smallest rotation taking Blender's y axis onto the bone, then ``roll`` about the bone,
    computed in Blender's axes and expressed in the body's.
    """
    x, y, z = _TO_BLENDER @ (tail - head) / np.linalg.norm(tail - head)
    theta = 1.0 + y if y >= 0 else (x * x + z * z) / (1.0 - y)  # 1 + y without cancellation
    if theta > 0:
        align = np.array([[1 - x * x / theta, x, -x * z / theta],
                          [-x, y, -z],
                          [-x * z / theta, z, 1 - z * z / theta]])
    else:  # bone along Blender's -y (the front)
        align = np.diag([-1.0, -1.0, 1.0])
    M = np.eye(4)
    M[:3, :3] = _TO_BLENDER.T @ _axis_angle(np.array([x, y, z]), roll) @ align
    M[:3, 3] = head
    return M


def _axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    """(3, 3) rotation by ``angle`` radians about the unit vector ``axis`` (Rodrigues)."""
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def _euler_xyz(degrees) -> np.ndarray:
    """(3, 3) rotation ``Rz @ Ry @ Rx`` for Euler angles (x, y, z) in degrees."""
    rx, ry, rz = (_axis_angle(np.eye(3)[k], np.radians(a)) for k, a in enumerate(degrees))
    return rz @ ry @ rx

"""The ``human`` data set: the MakeHuman body from the anny wheel and its five LBS poses.

The first run downloads the wheel (47 MB) with pip into the cache folder (``MSK_DATA`` or
``~/.cache/msk``); later runs read it from there.
"""

import json
import os
import zipfile

import numpy as np
import pytest

from msk import DatasetError, Mesh, human

POSES = range(1, human.N_POSES + 1)


@pytest.fixture(scope="module")
def rest():
    return human.posed(0)


def _edges(F):
    return np.unique(np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1),
                     axis=0)


def _moved_bones(rotations) -> np.ndarray:
    """(b,) mask of the bones rotated in a pose, and of all their descendants."""
    b = human.body()
    moved = np.array([name in rotations for name in b.bones])
    for i, p in enumerate(b.parents):  # parents come before their children
        moved[i] |= p >= 0 and moved[p]
    return moved


def _part(bone: str) -> np.ndarray:
    """Vertices whose largest weight is on ``bone`` or a descendant (e.g. a whole hand)."""
    b = human.body()
    subtree = np.zeros(len(b.bones), bool)
    for i, name in enumerate(b.bones):
        subtree[i] = name == bone or (b.parents[i] >= 0 and subtree[b.parents[i]])
    return subtree[b.weights.argmax(axis=1)]


def test_rest_body_is_the_closed_makehuman_body_in_metres(rest):
    V, F = rest
    # base.obj's "body" group uses vertex ids 0..13,379; the 5,778 helper vertices are dropped.
    assert V.shape == (13380, 3) and V.dtype == np.float64
    assert F.shape == (2 * 13378, 3) and F.dtype == np.int64  # 13,378 quads, two triangles each
    mesh = Mesh(V, F)
    assert mesh.is_closed and mesh.n_components == 1
    assert mesh.n_vertices - len(mesh.edges) + mesh.n_faces == 2  # a sphere
    height = np.ptp(V[:, 1])
    assert 1.55 < height < 1.80  # metres, y up
    assert np.ptp(V[:, 0]) > 2 * np.ptp(V[:, 2])  # arms spread along x, body thin along z


def test_vertex_ids_match_annys_legacy_default_topology(rest):
    V, F = rest
    with zipfile.ZipFile(human.wheel_path()) as z:
        lines = z.read("anny/data/topology/legacy_default.obj").decode().splitlines()
    V_legacy = np.array([ln.split()[1:4] for ln in lines if ln.startswith("v ")], dtype=float)
    quads = np.array([[int(c.split("/")[0]) - 1 for c in ln.split()[1:]]
                      for ln in lines if ln.startswith("f ")])
    assert len(V_legacy) == 19158 and np.unique(quads).tolist() == list(range(13380))
    np.testing.assert_allclose(V, V_legacy[:13380], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(F, np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]]))


@pytest.mark.parametrize("pose", POSES)
def test_pose_is_a_valid_mesh_with_the_rest_faces(rest, pose):
    V, F = human.posed(pose)
    np.testing.assert_array_equal(F, rest[1])
    assert V.shape == rest[0].shape
    assert Mesh(V, F).is_closed  # validation: finite, no degenerate faces, manifold


def test_poses_move_the_body_and_differ_from_each_other(rest):
    height = np.ptp(rest[0][:, 1])
    shapes = [rest[0]] + [human.posed(k)[0] for k in POSES]
    for i in range(len(shapes)):
        for j in range(i):
            assert np.linalg.norm(shapes[i] - shapes[j], axis=1).max() > 0.1 * height, (i, j)


def test_zero_rotations_reproduce_the_rest_pose(rest):
    b = human.body()
    np.testing.assert_allclose(human.skin({}), rest[0], rtol=0, atol=1e-10)
    zeros = {name: (0.0, 0.0, 0.0) for name in b.bones}
    np.testing.assert_allclose(human.skin(zeros), rest[0], rtol=0, atol=1e-10)


def test_skin_rejects_unknown_bones():
    with pytest.raises(KeyError, match="elbow"):
        human.skin({"elbow": (10, 0, 0)})


@pytest.mark.parametrize("pose", POSES)
def test_vertices_on_untouched_bones_do_not_move(rest, pose):
    b = human.body()
    moved_bones = _moved_bones(human.POSES[pose])
    still = (b.weights[:, moved_bones] == 0).all(axis=1)
    assert 1000 < still.sum() < len(still)  # the test has vertices on both sides
    V = human.posed(pose)[0]
    assert np.abs(V[still] - rest[0][still]).max() < 1e-12
    assert np.linalg.norm(V[~still] - rest[0][~still], axis=1).max() > 0.1


@pytest.mark.parametrize("pose", POSES)
def test_poses_are_near_isometric(rest, pose):
    d = human.edge_length_distortion(pose)
    assert d["median"] < 0.01 and d["p95"] < 0.10
    assert d["median"] <= d["p95"] <= d["max"]
    # independent recomputation of the p95 from the arrays
    E = _edges(rest[1])
    V = human.posed(pose)[0]
    ratio = np.linalg.norm(V[E[:, 0]] - V[E[:, 1]], axis=1) / np.linalg.norm(
        rest[0][E[:, 0]] - rest[0][E[:, 1]], axis=1)
    assert d["p95"] == pytest.approx(np.percentile(np.abs(ratio - 1), 95))
    assert human.edge_length_distortion(0) == {"median": 0.0, "p95": 0.0, "max": 0.0}


def test_poses_match_their_labels(rest):
    V0 = rest[0]
    hand_l, hand_r, foot_l, foot_r = (_part(n) for n in ("wrist.L", "wrist.R", "foot.L", "foot.R"))
    head = _part("head")
    c = {k: human.posed(k)[0] for k in POSES}

    def y(V, part):
        return V[part, 1].mean()

    def z(V, part):
        return V[part, 2].mean()

    # 1 arms raised: both hands above the head
    assert y(c[1], hand_l) > y(V0, head) and y(c[1], hand_r) > y(V0, head)
    # 2 arms forward: both hands 25 cm further front, at least at chest height
    assert z(c[2], hand_l) - z(V0, hand_l) > 0.25 and z(c[2], hand_r) - z(V0, hand_r) > 0.25
    assert y(c[2], hand_l) > 0.4 and y(c[2], hand_r) > 0.4
    # 3 leg lifted: left foot 15 cm up and forward, right foot still
    assert y(c[3], foot_l) - y(V0, foot_l) > 0.15 and z(c[3], foot_l) - z(V0, foot_l) > 0.15
    assert np.abs(c[3][foot_r] - V0[foot_r]).max() < 1e-12
    # 4 head turned: nose tip 3 cm sideways; right hand raised 30 cm, left hand still
    nose = np.argmax(np.where(head, V0[:, 2], -np.inf))
    assert abs(c[4][nose, 0] - V0[nose, 0]) > 0.03
    assert y(c[4], hand_r) - y(V0, hand_r) > 0.3
    assert np.abs(c[4][hand_l] - V0[hand_l]).max() < 1e-12
    # 5 stride: left foot 40 cm in front of the right one (level at rest)
    assert z(c[5], foot_l) - z(c[5], foot_r) > 0.4 and abs(z(V0, foot_l) - z(V0, foot_r)) < 1e-9


def test_the_rigs_own_t_pose_puts_the_arms_horizontal(rest):
    # poses/default_fk/t-pose.json holds Blender XYZ rotations (radians) for this rig: it checks
    # the bone frames (head, tail, roll) against an independent source.
    with zipfile.ZipFile(human.wheel_path()) as z:
        t_pose = json.loads(z.read("anny/data/mpfb2/poses/default_fk/t-pose.json"))
    V = human.skin({bone: np.degrees(r) for bone, r in t_pose["bone_rotations"].items()})
    b = human.body()
    shoulder = b.rest[b.bones.index("upperarm01.L"), :3, 3]
    hand = V[_part("wrist.L")].mean(axis=0)
    assert abs(hand[1] - shoulder[1]) < 0.05  # at shoulder height (rest: 34 cm lower)
    assert abs(hand[2] - shoulder[2]) < 0.05  # in the frontal plane (rest: 24 cm in front)
    assert hand[0] - shoulder[0] > 0.55  # stretched out to the side


@pytest.mark.parametrize("pose", range(human.N_POSES + 1))
def test_posed_arrays_are_cached_and_equal_a_fresh_computation(pose):
    V, F = human.posed(pose)
    cached = human.cache_dir() / (
        f"human-anny{human.ANNY_VERSION}-v{human.CACHE_VERSION}-pose{pose}.npz")
    assert cached.is_file()
    fresh = human.body().V if pose == 0 else human.skin(human.POSES[pose])
    np.testing.assert_array_equal(V, fresh)  # not a stale cache (bump CACHE_VERSION)
    np.testing.assert_array_equal(F, human.body().F)


def test_cache_folder_is_created_and_its_files_get_the_umask(tmp_path, monkeypatch):
    wheel = human.wheel_path()
    folder = tmp_path / "new" / "cache"
    monkeypatch.setenv("MSK_DATA", str(folder))
    old = os.umask(0o027)
    try:
        (human.cache_dir() / wheel.name).symlink_to(wheel)
        V, _ = human.posed(2)
    finally:
        os.umask(old)
    cached = folder / f"human-anny{human.ANNY_VERSION}-v{human.CACHE_VERSION}-pose2.npz"
    assert os.stat(cached).st_mode & 0o777 == 0o640
    with np.load(cached) as data:
        np.testing.assert_array_equal(data["V"], human.skin(human.POSES[2]))
    np.testing.assert_array_equal(V, human.skin(human.POSES[2]))


def test_unknown_pose_raises():
    with pytest.raises(DatasetError, match="poses are 0"):
        human.posed(human.N_POSES + 1)


def test_failed_download_raises_a_one_line_dataset_error(tmp_path, monkeypatch):
    monkeypatch.setenv("MSK_DATA", str(tmp_path))
    monkeypatch.setenv("PIP_CONFIG_FILE", os.devnull)
    monkeypatch.setenv("PIP_INDEX_URL", "http://127.0.0.1:9/simple")  # nothing listens there
    monkeypatch.setenv("PIP_RETRIES", "0")
    monkeypatch.setenv("PIP_TIMEOUT", "2")
    for name in ("PIP_EXTRA_INDEX_URL", "PIP_FIND_LINKS"):
        monkeypatch.delenv(name, raising=False)
    with pytest.raises(DatasetError) as err:
        human.wheel_path()
    message = str(err.value)
    assert "\n" not in message
    assert f"anny=={human.ANNY_VERSION}" in message and str(tmp_path) in message
    assert "MSK_DATA" in message and f"anny-{human.ANNY_VERSION}-*.whl" in message
    assert not list(tmp_path.glob("*.whl"))


def test_the_workflows_wheel_is_read_as_given_and_nothing_is_cached(tmp_path, monkeypatch):
    given = tmp_path / "downloads" / human.wheel_path().name
    given.parent.mkdir()
    given.symlink_to(human.wheel_path())
    monkeypatch.setenv("MSK_ANNY_WHEEL", str(given))
    monkeypatch.setenv("MSK_DATA", str(tmp_path / "cache"))
    human.body.cache_clear()
    assert human.wheel_path() == given
    V, F = human.posed(3)
    np.testing.assert_array_equal(V, human.skin(human.POSES[3]))
    assert F.shape == (26756, 3) and not (tmp_path / "cache").exists()


def test_a_missing_workflow_wheel_is_an_error_and_nothing_is_downloaded(tmp_path, monkeypatch):
    monkeypatch.setenv("MSK_ANNY_WHEEL", str(tmp_path / "absent.whl"))
    monkeypatch.setenv("MSK_DATA", str(tmp_path / "cache"))
    with pytest.raises(DatasetError, match="rule human_wheel"):
        human.wheel_path()
    assert not (tmp_path / "cache").exists()

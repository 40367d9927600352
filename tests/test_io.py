"""Reading keeps the file's vertex order; writing is atomic and reads back."""

import os
import re
import stat
import subprocess
import sys

import numpy as np
import pytest

import msk
from msk import MeshError
from msk.io import read_mesh, write_ply, write_values
from msk.render import figure_grid, render

UMASK = 0o027   # neither mkstemp's 0600 nor the usual 0644: new files must be 0640


def _mode(path) -> int:
    return stat.S_IMODE(os.stat(path).st_mode)


def _obj_text(V, F, *, negative=False):
    lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in V.tolist()]
    n = len(V)
    for f in F.tolist():
        idx = [i - n if negative else i + 1 for i in f]
        lines.append("f " + " ".join(f"{i}/{i}/{i}" for i in idx))
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("negative", [False, True])
def test_obj_round_trip_preserves_order_exactly(tmp_path, negative):
    mesh = msk.load_mesh("cow")
    rng = np.random.default_rng(0)
    perm = rng.permutation(mesh.n_vertices)            # a vertex order no sorting would produce
    inverse = np.argsort(perm)
    V, F = mesh.V[perm], inverse[mesh.F]
    path = tmp_path / "cow.obj"
    path.write_text(_obj_text(V, F, negative=negative))
    back = read_mesh(path)
    np.testing.assert_array_equal(back.V, V)
    np.testing.assert_array_equal(back.F, F)


def test_ply_and_off_and_stl_read_back(tmp_path):
    import meshio

    mesh = msk.sphere(2)
    for suffix in [".ply", ".off"]:
        path = tmp_path / f"s{suffix}"
        meshio.write(path, meshio.Mesh(mesh.V, [("triangle", mesh.F)]))
        back = read_mesh(path)
        np.testing.assert_allclose(back.V, mesh.V, atol=1e-6)
        np.testing.assert_array_equal(back.F, mesh.F)
    path = tmp_path / "s.stl"
    meshio.write(path, meshio.Mesh(mesh.V, [("triangle", mesh.F)]))
    back = read_mesh(path)                              # STL: corners joined by position
    assert back.n_vertices == mesh.n_vertices and back.n_faces == mesh.n_faces
    assert back.area == pytest.approx(mesh.area, rel=1e-5)


def test_quad_face_is_reported_with_file_and_line(tmp_path):
    path = tmp_path / "quad.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n")
    with pytest.raises(MeshError, match=r"quad.obj:5: face 0 has 4 corners"):
        read_mesh(path)


def test_unknown_name_and_missing_file():
    with pytest.raises(msk.DatasetError, match="unknown data set 'nope'"):
        msk.load_mesh("nope")
    with pytest.raises(MeshError, match="no such file"):
        msk.load_mesh("/nonexistent/x.obj")


def test_write_ply_with_values_reads_back_in_meshlab_layout(tmp_path):
    import meshio

    mesh = msk.sphere(1)
    values = mesh.V[:, 2].copy()
    path = tmp_path / "k.ply"
    write_values(path, values, mesh)
    back = meshio.read(path)
    np.testing.assert_allclose(back.points, mesh.V, atol=1e-6)
    np.testing.assert_allclose(back.point_data["quality"], values, atol=1e-6)
    top = np.argmax(values)
    # meshio reads uchar as int8
    red, blue = (np.asarray(back.point_data[c]).view(np.uint8) for c in ("red", "blue"))
    assert red[top] > 100 and blue[top] < 50 and blue[np.argmin(values)] > 100


def test_npy_csv_round_trip(tmp_path):
    values = np.random.default_rng(1).normal(size=50)
    write_values(tmp_path / "v.npy", values)
    np.testing.assert_array_equal(np.load(tmp_path / "v.npy"), values)
    write_values(tmp_path / "v.csv", values)
    data = np.loadtxt(tmp_path / "v.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(data[:, 1], values)
    np.testing.assert_array_equal(data[:, 0], np.arange(50))


def test_failed_write_leaves_nothing_behind(tmp_path):
    mesh = msk.sphere(1)
    with pytest.raises(ValueError, match="3 values for 42 vertices"):
        write_values(tmp_path / "bad.ply", np.zeros(3), mesh)
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(ValueError):                     # fails half-way through writing
        write_ply(tmp_path / "bad2.ply", mesh, values=np.zeros((42, 2)))
    assert list(tmp_path.iterdir()) == []


def test_written_files_get_a_new_files_permissions(tmp_path):
    mesh = msk.sphere(1)
    old = os.umask(UMASK)
    try:
        write_values(tmp_path / "v.npy", np.zeros(42))
        write_values(tmp_path / "v.csv", np.zeros(42))
        write_values(tmp_path / "v.ply", np.zeros(42), mesh)
        write_ply(tmp_path / "m.ply", mesh)
        image = render(mesh, size=(16, 16), path=tmp_path / "r.png")
        figure_grid([image], None, 1, tmp_path / "g.png")
        open(tmp_path / "plain.txt", "w").close()        # what open() gives under this umask
    finally:
        os.umask(old)
    modes = {path.name: _mode(path) for path in tmp_path.iterdir()}
    assert len(modes) == 7 and set(modes.values()) == {0o666 & ~UMASK}, modes


def test_writing_into_a_missing_folder_names_it_and_creates_nothing(tmp_path):
    mesh = msk.sphere(1)
    folder = tmp_path / "no" / "such"
    writers = [lambda: write_values(folder / "v.npy", np.zeros(42)),
               lambda: write_values(folder / "v.ply", np.zeros(42), mesh),
               lambda: write_ply(folder / "m.ply", mesh),
               lambda: render(mesh, size=(16, 16), path=folder / "r.png")]
    for write in writers:
        with pytest.raises(FileNotFoundError, match=f"folder {re.escape(str(folder))} does not exist"):
            write()
    assert list(tmp_path.iterdir()) == []


def _msk(*args, **options):
    return subprocess.run([sys.executable, "-m", "msk.cli", *args], capture_output=True, text=True,
                          **options)


def test_cli_kernel_output_folder_must_exist_and_the_file_gets_the_umask(tmp_path):
    args = ["kernel", "patch", "--kind", "prebiharmonic", "-y", "840", "--scale", "0.1", "-o"]
    missing = tmp_path / "no" / "such" / "b.ply"
    failed = _msk(*args, str(missing))
    assert failed.returncode == 2 and failed.stderr.count("\n") == 1, failed.stderr
    assert f"folder {missing.parent} does not exist" in failed.stderr
    assert list(tmp_path.iterdir()) == []
    done = _msk(*args, str(tmp_path / "b.ply"), umask=UMASK)
    assert done.returncode == 0, done.stderr
    assert _mode(tmp_path / "b.ply") == 0o666 & ~UMASK


def test_cli_info_and_errors(tmp_path):
    out = _msk("info", "cow", "--json")
    assert out.returncode == 0
    import json

    info = json.loads(out.stdout)
    mesh = msk.load_mesh("cow")
    assert info["vertices"] == 2904 and info["area"] == pytest.approx(mesh.area)
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
    out = _msk("info", str(bad))
    assert out.returncode == 2
    assert out.stderr.count("\n") == 1 and "Traceback" not in out.stderr
    assert "bad.obj" in out.stderr and "face 0 refers to vertex [0, 1, 8]" in out.stderr


def test_cli_datasets_lists_every_name_with_licence():
    out = _msk("datasets")
    assert out.returncode == 0
    for name, dataset in msk.DATASETS.items():
        line = next(row for row in out.stdout.splitlines() if row.split()[0] == name)
        assert dataset.licence in line and str(dataset.vertices) in line


def test_cli_kernel_writes_the_api_kernel_and_fails_cleanly(tmp_path):
    out = tmp_path / "k.npy"
    done = _msk("kernel", "patch", "--kind", "prebiharmonic", "--vertex", "840", "--scale", "0.02",
                "-o", str(out))
    assert done.returncode == 0, done.stderr
    expected = msk.prebiharmonic_kernel(msk.load_mesh("patch"), 840, scale=0.02).values
    np.testing.assert_allclose(np.load(out), expected, atol=1e-9)
    for args, message in [(["--vertex", "99999", "--scale", "0.1"], "valid vertices are 0..1680"),
                          (["--vertex", "0", "--scale", "-1"], "scale must be > 0")]:
        bad = tmp_path / "bad.ply"
        failed = _msk("kernel", "patch", "--kind", "biharmonic", *args, "-o", str(bad))
        assert failed.returncode == 2 and message in failed.stderr
        assert failed.stderr.count("\n") == 1 and not bad.exists()
    assert _msk("tmax", "patch", "--vertex", "840", "--kind", "prebiharmonic").stdout.strip() \
        == f"{msk.load_mesh('patch').area:.12g}"


def test_cli_heat_methods_are_the_api_ones(tmp_path):
    from msk.cli import build_parser
    from msk.spectral import HEAT_METHODS

    args = ["kernel", "cow", "--kind", "heat", "-y", "1", "--t", "0.1", "-o", "h.npy"]
    assert build_parser().parse_args(args).method == "auto"
    for method in HEAT_METHODS:
        assert build_parser().parse_args([*args, "--method", method]).method == method
    with pytest.raises(SystemExit):
        build_parser().parse_args([*args, "--method", "chebyshev"])
    out = tmp_path / "h.npy"
    done = _msk("kernel", "cow", "--kind", "heat", "--vertex", "100", "--t", "0.01", "--method",
                "rational", "-o", str(out))
    assert done.returncode == 0, done.stderr
    expected = msk.heat_kernel(msk.load_mesh("cow"), 100, 0.01, method="rational").values
    np.testing.assert_allclose(np.load(out), expected, rtol=1e-12, atol=0)

"""Every generated mesh is a function of its input and parameters alone: the same bytes in two
fresh processes and in one process after other pymeshlab work (issue: pymeshlab's isotropic
remeshing took an unset parameter from memory and gave the cow at 1,600 vertices as 1,606 or as
1,559 vertices with an edge on four faces).

Run as a script, this file prints the fingerprints of every kind of variant as JSON.
"""

import hashlib
import json
import subprocess
import sys

import numpy as np
import pytest

import msk
from msk import meshlab
from msk import variants as mv
from msk.errors import MeshError
from msk.repro.timing import resized


def fingerprint(mesh) -> str:
    """sha256 of the vertex and face arrays, 16 hex digits."""
    return hashlib.sha256(np.ascontiguousarray(mesh.V).tobytes()
                          + np.ascontiguousarray(mesh.F, dtype=np.int64).tobytes()).hexdigest()[:16]


def fingerprints() -> dict:
    """Every kind of generated mesh the workflow makes, on the cow (and the human's pose)."""
    cow = msk.load_mesh("cow")
    made = {
        "remeshed to a size (Table 1)": resized(cow, 1600),
        "remeshed to an edge length": mv.remeshed(cow, target_edge=0.06).mesh,
        "decimated": mv.first_valid_decimation(cow, 900, range(12)).mesh,
        "subdivided, midpoint": mv.subdivided(cow, 6000).mesh,
        "subdivided, butterfly": mv.subdivided(cow, 6000, scheme="butterfly").mesh,
        "noise": mv.noisy(cow, 0.3, seed=0, direction="isotropic").mesh,
        "plane cut": mv.plane_cut(cow, [0, 0, 1], 0.569, keep="negative").mesh,
        "plane cut, remeshed": mv.plane_cut(cow, [0, 0, 1], 0.569, keep="negative",
                                            remesh=True).mesh,
        "bent": mv.bent(cow, angle_deg=30).mesh,
        "human pose": mv.human_pose(1).mesh,
    }
    return {what: fingerprint(mesh) for what, mesh in made.items()}


def other_pymeshlab_work() -> None:
    """Filters with parameters other than msk's, leaving their state in this process: MeshLab
    takes the remeshing's defaults from its last call."""
    bone = msk.load_mesh("bone")
    ms = meshlab.meshset(bone.V, bone.F)
    ms.meshing_isotropic_explicit_remeshing(iterations=2, adaptive=True, checksurfdist=False,
                                            featuredeg=10, smoothflag=False, reprojectflag=False)
    ms.meshing_surface_subdivision_midpoint(iterations=1)
    ms.generate_polyline_from_planar_section(createsectionsurface=True)


@pytest.fixture(scope="module")
def in_fresh_processes():
    runs = [subprocess.run([sys.executable, __file__], capture_output=True, text=True, check=True)
            for _ in range(2)]
    return [json.loads(run.stdout) for run in runs]


def test_two_fresh_processes_make_the_same_bytes(in_fresh_processes):
    first, second = in_fresh_processes
    assert first == second


def test_after_other_pymeshlab_work_the_same_bytes(in_fresh_processes):
    other_pymeshlab_work()
    assert fingerprints() == in_fresh_processes[0]


def test_a_filter_call_missing_a_parameter_is_refused():
    cow = msk.load_mesh("cow")
    ms = meshlab.meshset(cow.V, cow.F)
    with pytest.raises(ValueError, match=r"missing \['checksurfdist'"):
        meshlab.apply(ms, "meshing_isotropic_explicit_remeshing", iterations=1, adaptive=False,
                      selectedonly=False, targetlen=meshlab.absolute(0.05), featuredeg=30.0,
                      maxsurfdist=meshlab.percentage(1), splitflag=True, collapseflag=True,
                      swapflag=True, smoothflag=True, reprojectflag=True)


# Without the surface-distance check, 2 of the 6 remeshings of the cow towards 1,600 vertices
# leave an edge on four faces (one of them the 1,559-vertex mesh that failed the workflow), and
# none is within 1 % of the size: remeshed() must go on past them and return the closest valid one.
def test_remeshing_to_a_size_goes_past_invalid_meshes():
    cow = msk.load_mesh("cow")
    edge = 0.04373965462570355                      # the remeshing that gave 1,559 vertices
    with pytest.raises(MeshError, match="shared by 4 faces"):
        msk.Mesh(*meshlab.remesh_isotropic(cow.V, cow.F, edge, iterations=5, feature_deg=180,
                                           max_surface_distance=None))
    v = mv.remeshed(cow, 1600, max_surface_distance=None)
    assert abs(v.mesh.n_vertices - 1600) <= 0.05 * 1600
    assert "2 of 6 remeshings tried were not valid meshes" in v.description


def test_remeshing_to_an_edge_length_retries_a_longer_edge():
    cow = msk.load_mesh("cow")
    v = mv.remeshed(cow, target_edge=0.04373965462570355, max_surface_distance=None)
    assert "edge length 0.04418" in v.description               # 1 % longer
    assert "1 of 2 remeshings tried were not valid meshes" in v.description


def test_heat_kernel_and_eigenpairs_do_not_depend_on_the_random_state():
    """expm_multiply draws from numpy's global random state, ARPACK starts from its own: the
    same request on a new copy of the mesh, after other draws and eigensolves, gives the same bytes."""
    from msk.spectral import heat_kernel, laplace_eigenpairs

    def run():
        mesh = msk.sphere()
        return (heat_kernel(mesh, 5, 0.01, method="expm").values.tobytes(),
                laplace_eigenpairs(mesh, 40)[1].tobytes())

    first = run()
    later = msk.sphere()
    laplace_eigenpairs(later, 64)                    # a larger request first, on the same mesh
    assert laplace_eigenpairs(later, 40)[1].tobytes() == first[1]
    np.random.seed(12345)
    np.random.standard_normal(1000)
    laplace_eigenpairs(msk.torus(), 20)
    assert run() == first


if __name__ == "__main__":
    print(json.dumps(fingerprints()))

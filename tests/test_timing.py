"""Timing helpers: the capped forked call and meshes brought to a size."""

import time

import numpy as np
import pytest

import msk
from msk.repro.timing import resized, timed_call


def test_timed_call_returns_the_childs_result_and_time():
    table = np.arange(5.0)          # built in the parent, seen by the forked child

    def fn():
        time.sleep(0.05)
        return {"sum": float(table.sum())}

    seconds, info = timed_call(fn, cap=30)
    assert info["sum"] == 10.0
    assert seconds >= 0.05
    assert 0 <= info["cpu_seconds"] < 0.05          # sleeping uses no CPU

    def busy():
        end = time.process_time() + 0.2
        while time.process_time() < end:
            pass
        return {}

    seconds, info = timed_call(busy, cap=30)
    assert 0.2 <= info["cpu_seconds"] <= seconds + 0.01


def test_timed_call_stops_at_the_cap_and_reports_errors():
    start = time.perf_counter()
    assert timed_call(lambda: time.sleep(60) or {}, cap=0.3) == (None, None)
    assert time.perf_counter() - start < 30       # killed, not waited for

    def broken():
        raise ValueError("no such kernel")

    seconds, info = timed_call(broken, cap=30)
    assert seconds is None and info == {"error": "ValueError: no such kernel"}
    with pytest.raises(ValueError, match="cap"):
        timed_call(dict, cap=0)


def test_resized_subdivides_or_remeshes_to_the_size():
    cow = msk.load_mesh("cow")
    assert resized(cow, cow.n_vertices) is cow
    patch = msk.patch()                            # 41 x 41 grid -> 81 x 81 after one round
    fine = resized(patch, 81 * 81)
    assert fine.n_vertices == 81 * 81 and fine.area == pytest.approx(patch.area, rel=1e-12)
    # below and above: remeshed, within 1 %; the coarser, the more of the horns and hooves is cut
    for n, area_tolerance in ((1000, 0.1), (11000, 0.03)):
        other = resized(cow, n)
        assert abs(other.n_vertices - n) <= 0.01 * n and other.is_closed
        assert other.area == pytest.approx(cow.area, rel=area_tolerance)

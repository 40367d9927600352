"""Helpers of the timing experiments (Table 1): a call timed in a forked child and stopped at a cap,
and one shape brought to a given number of vertices.

:func:`timed_call` runs the call in a child forked from this process, so the child sees every
operator already built and cached here (the Laplacian, the areas, a factorisation), and the time
is measured inside it around the call alone. A call still running at the cap is killed: the
paper's Table 1 reports such calls as ">600".
"""

from __future__ import annotations

import multiprocessing
import time
from collections.abc import Callable

from msk import variants
from msk.mesh import Mesh


def timed_call(fn: Callable[[], dict], cap: float) -> tuple[float | None, dict | None]:
    """Run ``fn()`` in a forked child and time it there, giving up after ``cap`` seconds.

    Parameters
    ----------
    fn : callable returning a dict (picklable), e.g. facts about the result
    cap : seconds, > 0

    Returns
    -------
    (seconds, info)
        ``fn``'s wall time and its dict, with ``info["cpu_seconds"]`` the CPU time of the child
        during the call (all its threads; the wall time on an idle core for a one-thread call,
        and steadier than it on a shared machine); ``(None, None)`` if it did not finish within
        ``cap`` seconds of wall time (the child is killed); ``(None, {"error": "Type: message"})``
        if it raised.
    """
    if not cap > 0:
        raise ValueError(f"cap must be > 0 seconds, got {cap}")
    context = multiprocessing.get_context("fork")
    receive, send = context.Pipe(duplex=False)

    def child():
        start, cpu = time.perf_counter(), time.process_time()
        try:
            info = fn()
        except Exception as exc:  # noqa: BLE001  (reported to the parent, which goes on)
            send.send((None, {"error": f"{type(exc).__name__}: {exc}"}))
            return
        send.send((time.perf_counter() - start, info | {"cpu_seconds": time.process_time() - cpu}))

    process = context.Process(target=child, daemon=True)
    process.start()
    send.close()
    result = (None, None)
    if receive.poll(cap):
        try:
            result = receive.recv()
        except EOFError:
            process.join()
            raise RuntimeError(f"the timed call died in its child (exit code {process.exitcode})") from None
    if process.is_alive():
        process.kill()
    process.join()
    receive.close()
    return result


def resized(mesh: Mesh, n: int) -> Mesh:
    """``mesh`` brought to about ``n`` vertices (within 1 % where remeshing can reach it).

    The mesh itself if it is within 1 % of ``n``; its midpoint subdivision (the same triangles,
    each split into four) if that is within 1 % of ``n``; otherwise its isotropic remeshing to
    ``n`` vertices (:func:`msk.variants.remeshed`). Quadric decimation is not used: it leaves
    slivers that change the conditioning the solvers see (on the bunny at 53K vertices, the
    largest ``(W^-1 L)_ii`` was 500 times the remeshed mesh's), so a timing series of decimated
    meshes measures their shape as much as their size.

    Raises
    ------
    ValueError
        If ``n`` < 4.
    """
    if n < 4:
        raise ValueError(f"a mesh needs at least 4 vertices, asked {n}")
    if abs(mesh.n_vertices - n) <= 0.01 * n:
        return mesh
    if n > mesh.n_vertices:
        finer = variants.subdivided(mesh, n).mesh
        if abs(finer.n_vertices - n) <= 0.01 * n:
            return finer
    return variants.remeshed(mesh, n).mesh

"""The ``msk`` command line. Errors print one line on stderr and exit with status 2."""

from __future__ import annotations

import argparse
import json
import sys


def _cmd_datasets(args) -> None:
    from msk.datasets import DATASETS, PATH_1D

    rows = [(d.name, d.vertices, d.description, d.source, d.licence) for d in DATASETS.values()]
    rows.append(PATH_1D)
    width = max(len(r[0]) for r in rows)
    for name, n, description, source, licence in rows:
        print(f"{name:<{width}}  {n:>6} vertices  {description}  [{source}; {licence}]")


def _load(args):
    from msk.datasets import load_domain

    return load_domain(args.mesh, laplacian=args.laplacian, points=args.points,
                       n_neighbors=args.neighbors)


def _cmd_info(args) -> None:
    from msk.mesh import Mesh

    mesh = _load(args)
    if not isinstance(mesh, Mesh):
        summary = mesh.summary()
        print(json.dumps(summary) if args.json else "\n".join(
            f"{k:>19}: {v:.6g}" if isinstance(v, float) else f"{k:>19}: {v}" for k, v in summary.items()))
        return
    summary = mesh.summary()
    summary["valid"] = True  # load_mesh raises on an invalid mesh
    quality = mesh.quality.as_dict()
    if args.json:
        print(json.dumps(summary | quality))
        return
    advice = quality.pop("advice")
    for key, value in (summary | quality).items():
        print(f"{key:>19}: {value:.6g}" if isinstance(value, float) else f"{key:>19}: {value}")
    if mesh.quality.ill_conditioned:
        print(f"{'advice':>19}: {advice}")


def _cmd_kernel(args) -> None:
    from pathlib import Path

    from msk.io import require_folder, write_values

    out = Path(args.output)
    if out.suffix.lower() not in (".ply", ".npy", ".csv"):
        raise ValueError(f"{out}: output must end in .ply, .npy or .csv")
    require_folder(out)  # before the solve, not after it
    mesh = _load(args)
    if args.kind == "heat":
        from msk.spectral import heat_kernel

        if args.t is None:
            raise ValueError("the heat kernel takes --t (on the unit-area mesh), not --scale")
        result = heat_kernel(mesh, args.vertex, args.t, method=args.method)
        values, seconds = result.values, result.seconds
        label = f"heat t={args.t:g} ({args.method})"
    else:
        from msk.kernel import kernel

        k = kernel(mesh, args.vertex, args.kind, scale=args.scale, t=args.t, solver=args.solver,
                   formulation=args.formulation)
        values, seconds = k.values, k.seconds
        label = (f"{k.kind} t={k.t:.6g} scale={k.scale:.4g} t_max={k.t_max:.6g} solver={k.solver} "
                 f"support={int(k.support.sum())} vertices, KKT worst residual "
                 f"{k.certificate.worst:.1e}{' (limit kernel)' if k.is_limit else ''}")
    write_values(out, values, mesh)
    print(f"{out}: {label}, {seconds:.2f} s")


def _cmd_tmax(args) -> None:
    from msk.kernel import tmax

    print(f"{tmax(_load(args), args.vertex, args.kind):.12g}")


def _domain_options(p: argparse.ArgumentParser) -> None:
    from msk.operators import LAPLACIANS

    p.add_argument("--laplacian", default="cotan", choices=LAPLACIANS,
                   help="the mesh's Laplacian: cotan (the paper's, default) or intrinsic-delaunay")
    p.add_argument("--points", action="store_true",
                   help="take a mesh's vertices as a point cloud (.xyz, .npy and face-less .ply files "
                        "always are one)")
    p.add_argument("--neighbors", type=int, default=30,
                   help="point clouds: neighbours of each point's local triangulation (robust-laplacian)")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="msk",
        description="Multiscale pre-biharmonic and biharmonic kernels on meshes and point clouds.")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("datasets", help="list the named data sets with sizes, source and licence")
    p.set_defaults(run=_cmd_datasets)

    p = sub.add_parser("info", help="vertices, faces, area, components, boundary loops, validity, "
                                    "quality (stiffness, angles, needles, caps, tiny areas)")
    p.add_argument("mesh", help="data set name, mesh file (.obj .ply .off .stl) or point cloud "
                                "(.ply .xyz .npy)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    _domain_options(p)
    p.set_defaults(run=_cmd_info)

    p = sub.add_parser("kernel", help="one kernel column K(., y), written to .ply, .npy or .csv")
    p.add_argument("mesh", help="data set name, mesh file or point cloud")
    p.add_argument("--kind", required=True, choices=["prebiharmonic", "biharmonic", "heat"])
    p.add_argument("--vertex", "-y", required=True, type=int, help="index of the centre y")
    scale = p.add_mutually_exclusive_group(required=True)
    scale.add_argument("--scale", type=float, help="t / t_max (> 0; >= 1 gives the limit)")
    scale.add_argument("--t", type=float, help="absolute t (area units; heat: on unit area)")
    p.add_argument("--solver", default="auto",
                   help="auto, clarabel, clarabel-faer, osqp, cvxpy:CLARABEL, ...")
    p.add_argument("--formulation", default="nonneg", choices=["nonneg", "exact"],
                   help="P_t only: the paper's f >= 0 form or the exact |f| form")
    p.add_argument("--method", default="auto", choices=["auto", "expm", "rational", "spectral"],
                   help="heat only (msk.spectral.HEAT_METHODS; auto: expm where it is the faster, "
                        "else rational)")
    p.add_argument("-o", "--output", required=True, help="OUT.ply | OUT.npy | OUT.csv")
    _domain_options(p)
    p.set_defaults(run=_cmd_kernel)

    p = sub.add_parser("tmax", help="t_max of a kernel at a vertex (area units)")
    p.add_argument("mesh")
    p.add_argument("--vertex", "-y", required=True, type=int)
    p.add_argument("--kind", required=True, choices=["prebiharmonic", "biharmonic"])
    _domain_options(p)
    p.set_defaults(run=_cmd_tmax)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        args.run(args)
    except (ValueError, OSError, RuntimeError) as exc:
        message = " ".join(str(exc).split())
        print(f"msk {args.command}: error: {message}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())

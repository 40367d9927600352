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


def _cmd_info(args) -> None:
    from msk.datasets import load_mesh

    summary = load_mesh(args.mesh).summary()
    summary["valid"] = True  # load_mesh raises on an invalid mesh
    if args.json:
        print(json.dumps(summary))
        return
    for key, value in summary.items():
        print(f"{key:>16}: {value:.6g}" if isinstance(value, float) else f"{key:>16}: {value}")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="msk", description="Multiscale pre-biharmonic and biharmonic kernels on meshes.")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("datasets", help="list the named data sets with sizes, source and licence")
    p.set_defaults(run=_cmd_datasets)

    p = sub.add_parser("info", help="vertices, faces, area, components, boundary loops, validity")
    p.add_argument("mesh", help="data set name or mesh file (.obj .ply .off .stl)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=_cmd_info)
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

"""Exceptions raised by msk. Each is a ``ValueError`` or ``RuntimeError`` subclass whose message
names the offending item (file, vertex, face, parameter range)."""


class MeshError(ValueError):
    """A mesh is invalid, or a file cannot be read as a triangle mesh."""


class DatasetError(ValueError):
    """A data set name is unknown, or its source cannot be fetched."""


class KernelError(ValueError):
    """A kernel request makes no sense or has no solution (vertex, scale, t, kind, solver)."""


class SolverError(RuntimeError):
    """No solver returned a kernel that passes its KKT certificate."""

# Helpers shared by the rule files (the Snakefile includes this first; rules stay in rules/*.smk).


def kernel_file(mesh, kind, scale, y=None):
    """The cached kernel of ``mesh`` at vertex ``y`` (default: the mesh's centre in the config)."""
    return f"{WORK}/kernels/{mesh}/{kind}_y{CENTRES[mesh] if y is None else y}_s{scale:g}.npz"


def figures_dir(wildcards, input):
    """The folder holding the figures among a rule's inputs (so the path follows the files, not the config)."""
    folders = [os.path.dirname(f) for f in input if f.endswith(".png")]
    if not folders:
        raise ValueError("no figure (.png) among the inputs")
    return os.path.commonpath(folders)

# Helpers shared by the rule files (the Snakefile includes this first; rules stay in rules/*.smk).
from msk.human import ANNY_VERSION
from msk.repro.workflow import code_hashes

# The code each job runs, hashed once (its script and the msk modules that imports) by the script's path from
# the repository. A rule running msk gives it as params code=CODE[...], so editing a module reruns just the
# rules whose scripts import it (Snakemake's params trigger).
CODE = {os.path.relpath(script, workflow.basedir): digest for script, digest in code_hashes(
    [*glob.glob(os.path.join(workflow.basedir, "experiments", "*.py")),
     os.path.join(workflow.basedir, "benchmarks", "bench_solvers.py")],
    os.path.join(workflow.basedir, "msk")).items()}


def kernel_file(mesh, kind, scale, y=None):
    """The cached kernel of ``mesh`` at vertex ``y`` (default: the mesh's centre in the config)."""
    return f"{WORK}/kernels/{mesh}/{kind}_y{CENTRES[mesh] if y is None else y}_s{scale:g}.npz"


def figures_dir(wildcards, input):
    """The folder holding the figures among a rule's inputs (so the path follows the files, not the config)."""
    folders = [os.path.dirname(f) for f in input if f.endswith(".png")]
    if not folders:
        raise ValueError("no figure (.png) among the inputs")
    return os.path.commonpath(folders)


# The anny wheel holding the human (msk/human.py), downloaded by rule human_wheel (rules/downloads.smk).
# msk.human reads this file in every job, and neither downloads nor caches anything itself.
HUMAN_WHEEL = f"{WORK}/downloads/anny-{ANNY_VERSION}-py3-none-any.whl"
os.environ.update(MSK_ANNY_WHEEL=HUMAN_WHEEL)


def human_input(needed):
    """The anny wheel as an input of a job that reads the human (``needed``), else nothing."""
    return [HUMAN_WHEEL] if needed else []

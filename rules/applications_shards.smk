# The shapes, pairs and descriptor jobs (shards) of rules/applications.smk, from the config: functions
# only (included by it).

APP = config["applications"]
APP_CORR = APP["correspondence"]
APP_DIR = f"{WORK}/applications"
APP_KINDS = ["biharmonic", "heat", "global-biharmonic"]
APP_SECOND = APP_CORR["second"]["mesh"]
# (group, source, target): the true map is the vertex identity
APP_PAIRS = [("human poses", "human", f"human-pose-{k}") for k in APP_CORR["poses"]] + [
    (f"{APP_SECOND} bent", APP_SECOND, f"{APP_SECOND}-bent")]
APP_SOURCE = {s: s for _, s, _ in APP_PAIRS} | {t: s for _, s, t in APP_PAIRS}
APP_SHAPES = list(APP_SOURCE)
APP_KEYS = [(shape, kind) for shape in APP_SHAPES for kind in APP_KINDS]


def app_mesh(shape):
    return f"{APP_DIR}/meshes/{shape}.npz"


def app_descriptors(shape, kind):
    return f"{APP_DIR}/descriptors/{shape}_{kind}.npz"

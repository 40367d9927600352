"""Rule graphs (msk.repro.graphs): the accuracy, the labelled sets, the one-hot interpolation, the
baselines and the verdict."""

import numpy as np
import pandas as pd
import pytest

import msk
from msk.repro import graphs as G


def blobs(n_per=30, centres=((0, 0), (4, 0), (0, 4)), spread=1.0, seed=0):
    rng = np.random.default_rng(seed)
    X = np.concatenate([rng.normal(c, spread, (n_per, 2)) for c in centres])
    return X, np.repeat(np.arange(len(centres)), n_per)


# ---- the measures -----------------------------------------------------------------------------

def test_accuracy_hand_computed():
    # points 1..4 are scored: right at 1 and 3, wrong at 2 and 4; point 0 (labelled, wrong) is not
    assert G.accuracy([9, 1, 1, 2, 0], [0, 1, 2, 2, 1], [0]) == 0.5
    assert G.accuracy([0, 1, 1, 2, 0], [0, 1, 2, 2, 1], [2, 4]) == 1.0


def test_labelled_sets_nested_per_class_and_seeded():
    labels = np.repeat([0, 1, 2], [5, 6, 7])
    sets = G.labelled_sets(labels, [1, 2, 4], seed=3)
    for l, ids in sets.items():
        assert np.bincount(labels[ids]).tolist() == [l] * 3
    assert set(sets[1]) <= set(sets[2]) <= set(sets[4])
    again = G.labelled_sets(labels, [1, 2, 4], seed=3)
    assert all(np.array_equal(sets[l], again[l]) for l in sets)
    assert not np.array_equal(G.labelled_sets(labels, [4], seed=4)[4], sets[4])
    with pytest.raises(ValueError, match="class 0 has 5 points"):
        G.labelled_sets(labels, [5], seed=0)


def test_summary_mean_and_sample_std():
    table = pd.DataFrame({"method": ["b", "b", "a", "a", "a"], "labels_per_class": [1, 1, 1, 1, 2],
                          "seed": [0, 1, 0, 1, 0], "accuracy": [0.5, 0.7, 0.2, 0.4, 0.9],
                          "seconds": 0.0})
    s = G.summary_table(table)
    assert s.method.tolist() == ["b", "a", "a"]     # the table's order of methods
    assert s["mean"].tolist() == pytest.approx([0.6, 0.3, 0.9])
    assert s["std"].tolist() == pytest.approx([np.sqrt(0.02), np.sqrt(0.02), 0.0])
    assert s.seeds.tolist() == [2, 2, 1]


def test_heat_support_mass_hand_computed():
    # heat 4, 2, 1, 1 (unit masses), 86.5 % of 8 is 6.92: the first three nodes hold 7
    assert G.heat_support_mass([1, 4, 1, 2], [1, 1, 1, 1]) == 3.0
    assert G.heat_support_mass([1, 4, 1, 2], [1, 2, 1, 1]) == 4.0    # masses weigh the heat too


def test_spread_probes_fall_in_distinct_classes():
    anchors = np.arange(50)          # 10 classes of 5, class by class
    assert (G.spread(anchors, 5) // 5).tolist() == [0, 2, 4, 7, 9]
    assert G.spread(anchors[:3], 5).tolist() == [0, 1, 2]


# ---- the kernels' classifier -------------------------------------------------------------------

@pytest.fixture(scope="module")
def blob_graph():
    X, labels = blobs()
    return X, labels, msk.Graph.knn(X, 6)


@pytest.mark.parametrize("kind", ["prebiharmonic", "biharmonic", "heat"])
def test_one_hot_interpolant_reproduces_the_labels_at_the_anchors(blob_graph, kind):
    # the theorem of RBF interpolation: g(y_i) = g_i whenever M is non-singular
    X, labels, graph = blob_graph
    anchors = G.labelled_sets(labels, [3], seed=0)[3]
    columns = G.Columns(graph)
    t = 0.01 if kind == "heat" else graph.area / len(anchors)
    C = columns.matrix(kind, anchors, t)
    Y = G.one_hot(labels[anchors], [0, 1, 2])
    F, condition = G.interpolate_columns(C, anchors, Y)
    assert condition < 1e8
    assert np.abs(F[anchors] - Y).max() < 1e-9
    predicted, _ = G.classify(C, anchors, labels[anchors], [0, 1, 2])
    assert np.array_equal(predicted[anchors], labels[anchors])


def test_interpolate_columns_agrees_with_msk_interpolate(blob_graph):
    # a second implementation: msk.interpolate, one class column at a time
    X, labels, graph = blob_graph
    anchors = G.labelled_sets(labels, [2], seed=1)[2]
    C = G.Columns(graph).matrix("prebiharmonic", anchors, graph.area / len(anchors))
    Y = G.one_hot(labels[anchors], [0, 1, 2])
    F, _ = G.interpolate_columns(C, anchors, Y)
    for j in range(3):
        one = msk.interpolate(graph, anchors, Y[:, j], kernel="prebiharmonic", n_jobs=1)
        assert np.abs(F[:, j] - one).max() < 1e-8


def test_kernels_classify_separated_blobs(blob_graph):
    X, labels, graph = blob_graph
    anchors = G.labelled_sets(labels, [1], seed=0)[1]
    C = G.Columns(graph).matrix("prebiharmonic", anchors, graph.area / len(anchors))
    predicted, _ = G.classify(C, anchors, labels[anchors], [0, 1, 2])
    assert G.accuracy(predicted, labels, anchors) > 0.9


def test_singular_heat_matrix_falls_back_to_a_shorter_time(blob_graph):
    X, labels, graph = blob_graph
    anchors = G.labelled_sets(labels, [10], seed=0)[10]
    columns = G.Columns(graph)
    grid = 2.0 ** np.arange(-14.0, 2.1, 1.0)
    predicted, condition, used = G.heat_classify(columns, anchors, labels[anchors], [0, 1, 2], 4.0, grid)
    assert used < 4.0 and condition <= msk.interpolation.SINGULAR_CONDITION
    with pytest.raises(msk.errors.KernelError):
        G.interpolate_columns(columns.matrix("heat", anchors, 4.0), anchors, np.eye(30))


def test_matched_heat_t_round_trip(blob_graph):
    X, labels, graph = blob_graph
    grid = 2.0 ** np.arange(-10.0, -2.9, 1.0)
    target = G.heat_support_mass(msk.heat_kernel(graph, 7, grid[3]).values, graph.vertex_areas)
    assert G.matched_heat_t(graph, [7], target, grid) == grid[3]


def test_class_profile_concentrates_on_the_centres_class(blob_graph):
    X, labels, graph = blob_graph
    profile = G.class_profile(graph, labels, 0, ["prebiharmonic", "biharmonic"], graph.area / 3)
    for kind, part in profile.groupby("kind"):
        assert part.loc[part["mean"].idxmax(), "class"] == labels[0], kind


# ---- the baselines ------------------------------------------------------------------------------

def test_label_spreading_matches_scikit_learns_closed_form():
    # Zhou et al. 2004 as scikit-learn documents it: F = (I - alpha S)^-1 Y with S = D^-1/2 A D^-1/2
    # for its kNN connectivity A (rows: each point's k neighbours, itself included), alpha = 0.2;
    # its iterations converge (0.2^30 = 1e-21), so the transduction is argmax F
    from sklearn.neighbors import NearestNeighbors

    X, labels = blobs(n_per=15, spread=1.8, seed=2)
    labelled = G.labelled_sets(labels, [2], seed=0)[2]
    found = G.label_spreading(X, labels, labelled, neighbours=5)
    A = NearestNeighbors(n_neighbors=5).fit(X).kneighbors_graph(X, 5, mode="connectivity").toarray()
    np.fill_diagonal(A, 0)
    d_out, d_in = A.sum(axis=1), A.sum(axis=0)
    assert np.allclose(d_out, 4)
    # scipy's normed Laplacian of a directed graph uses the in-degrees (column sums), 1 where none
    root = np.sqrt(np.where(d_in > 0, d_in, 1.0))
    S = A / np.outer(root, root)
    Y = np.zeros((len(X), 3))
    Y[labelled, labels[labelled]] = 1
    F = np.linalg.solve(np.eye(len(X)) - 0.2 * S, Y)
    assert np.array_equal(found, F.argmax(axis=1))
    assert 0.5 < G.accuracy(found, labels, labelled) < 1.0      # not a trivial case


def test_nearest_labelled_hand_computed():
    X = np.array([[0.0], [1.0], [2.6], [3.0], [10.0]])
    labels = np.array([0, 0, 1, 1, 2])
    # labelled: points 0 (class 0) and 3 (class 1); 1.0 is nearer 0, 2.6 and 10 nearer 3
    assert G.nearest_labelled(X, labels, [0, 3]).tolist() == [0, 0, 1, 1, 1]


# ---- the verdict ----------------------------------------------------------------------------------

def synthetic(spreading, kernels):
    """A table with label spreading's and kernel methods' accuracies per labels per class (two
    seeds each, +-0.01 around the given mean)."""
    rows = []
    for method, means in {G.SPREADING: spreading, **kernels, G.NEAREST: [0.1] * len(spreading)}.items():
        for l, mean in zip([1, 5, 20], means):
            rows += [{"method": method, "labels_per_class": l, "seed": s, "accuracy": mean + d,
                      "seconds": 0.0} for s, d in enumerate([-0.01, 0.01])]
    return pd.DataFrame(rows)


def test_verdict_holds_when_a_kernel_is_within_two_points_everywhere():
    table = synthetic([0.7, 0.8, 0.9], {"P_t (t = Area/m)": [0.69, 0.6, 0.95],
                                        "B_t (t = Area/m)": [0.5, 0.785, 0.5]})
    outcome, text, name = G.verdict(table)
    assert outcome == "reproduced" and name == "graphs_summary.csv"
    assert "5: -1.5 points (B_t (t = Area/m)" in text and "at 3 of 3" in text


def test_verdict_partly_when_only_some_label_counts():
    table = synthetic([0.7, 0.8, 0.9], {"P_t (t = Area/m)": [0.75, 0.7, 0.85]})
    outcome, text, _ = G.verdict(table)
    assert outcome == "reproduced with a difference" and "at 1 of 3" in text


def test_verdict_does_not_hold_when_every_kernel_loses():
    # heat and 1-NN rows do not count, however good
    table = synthetic([0.7, 0.8, 0.9], {"P_t (t = 0.005 Area)": [0.6, 0.7, 0.87],
                                        G.HEAT: [0.99, 0.99, 0.99]})
    outcome, text, _ = G.verdict(table)
    assert outcome == "not reproduced" and "at 0 of 3" in text


def test_verdict_without_label_spreading():
    table = synthetic([0.7, 0.8, 0.9], {"P_t (t = Area/m)": [0.9] * 3})
    assert G.verdict(table[table.method != G.SPREADING])[0] == "not reproduced"

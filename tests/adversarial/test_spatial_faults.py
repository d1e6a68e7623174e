"""Spatial faults: bad mixtures, memories and plans that once came out wrong. Bounded, local."""

import gzip
import json

import numpy as np
import pytest

from comotion import InvalidInputError, UnknownNameError
from comotion.cli import main
from comotion.spatial import (
    METHODS,
    CommonSense,
    GaussianMixture,
    LabelledMixture,
    ObjectLocationMemory,
    count_corpus,
    ground,
    reduce,
    world_state,
)


def run_cli(capsys, *args):
    status = main([str(a) for a in args])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


# ------------------------------------------------------------------ item 9: exact counting
def _arcs(path, counts):
    lines = [f"milk\tmilk/NN/dobj/0 in/IN/prep/1 fridge/NN/pobj/2\t{n}\t2000,1" for n in counts]
    with gzip.open(path, "wt") as handle:
        handle.write("\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize("counts", [
    [99999999999999999999],
    [2**63 - 1, 10],
    [2**63 - 1, 2**63 - 1, 2**63 - 1],
    [5, 10**40, 7],
])
def test_corpus_counts_are_exact_beyond_int64(tmp_path, counts):
    result = count_corpus([_arcs(tmp_path / "a.gz", counts)], ["milk"], ["fridge"])
    assert result.counts["milk"]["fridge"] == sum(counts)
    assert result.n_obj["milk"] == sum(counts)
    assert result.prepositions["fridge"]["in"] == sum(counts)
    assert result.p_l()["milk"]["fridge"] == 1.0
    assert result.malformed == 0


def test_corpus_counts_stay_exact_across_two_files_and_workers(tmp_path):
    paths = [_arcs(tmp_path / f"{i}.gz", [2**63 - 1]) for i in range(2)]
    result = count_corpus(paths, ["milk"], ["fridge"], n_workers=2)
    assert result.n_obj["milk"] == 2 * (2**63 - 1)


# ------------------------------------------------------ item 10: asked for n, return n
def _scaled(variance, d, n=8, seed=0):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, d, d))
    cov = variance * (A @ A.transpose(0, 2, 1) + np.eye(d))
    return GaussianMixture(rng.uniform(0.5, 2.0, n), rng.normal(0, 1, (n, d)), cov)


@pytest.mark.slow
@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("d", [3, 4])
@pytest.mark.parametrize("variance", [1e150, 1e-6, 1.0])
def test_reduction_returns_exactly_the_components_asked_for(method, d, variance):
    g = _scaled(variance, d)
    for target in (1, 3):
        assert reduce(g, method, n_components=target).n_components == target


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("d", [3, 4])
def test_reduction_of_variances_lost_in_rounding_refuses_in_one_line(method, d):
    g = _scaled(1e-18, d)
    try:
        reduced = reduce(g, method, n_components=1)
    except InvalidInputError as error:
        message = str(error)
        assert "\n" not in message and "mixture.covariances" in message
        assert "positive definite" in message and "covariances[0]" not in message
    else:  # merging happened to stay representable: then exactly as asked
        assert reduced.n_components == 1


def test_reduction_merges_components_with_identical_means():
    g = GaussianMixture([1.0, 1.0, 1.0], np.zeros((3, 2)), np.array([np.eye(2)] * 3))
    for method in METHODS:
        reduced = reduce(g, method, n_components=1)
        assert reduced.members == ((0, 1, 2),)
        assert np.allclose(reduced.covariances[0], np.eye(2))


# --------------------------------------------------------- item 12: grounding says nowhere
def _grounding():
    rng = np.random.default_rng(0)
    fridge = rng.normal([0.0, 2.0, 1.0], 0.05, (6, 3))
    table = rng.normal([2.0, 0.0, 0.7], 0.05, (6, 3))
    means = np.vstack([fridge, table])
    labels = ("milk",) * 6 + ("cup",) * 6
    mixture = GaussianMixture(np.ones(12), means, np.array([0.01**2 * np.eye(3)] * 12))
    return ground(LabelledMixture(mixture, labels), CommonSense.table_i(), ("fridge", "table"),
                  n_components=2)


def test_locate_says_nowhere_far_from_every_cluster():
    grounding = _grounding()
    assert grounding.locate([0.0, 2.0, 1.0]) == "fridge"
    assert grounding.locate([2.0, 0.0, 0.7]) == "table"
    assert grounding.locate([10.0, 10.0, 0.0]) is None
    problem = world_state({"milk": grounding.locate([10.0, 10.0, 0.0]),
                           "cup": grounding.locate([2.0, 0.0, 0.7])},
                          ["fridge", "table"], [("milk", "fridge")])
    init = problem[problem.index("(:init"):problem.index("(:goal")]
    assert "(at milk" not in init and "(at cup table)" in init
    assert " milk " in problem  # still declared, so the goal can name it


def test_the_locate_gate_is_a_parameter_checked_on_input():
    with pytest.raises(InvalidInputError, match="max_mahalanobis must be"):
        ground(LabelledMixture(GaussianMixture([1.0], [[0.0, 0, 0]], [np.eye(3)]), ("milk",)),
               CommonSense.table_i(), ("fridge",), n_components=1, max_mahalanobis=0.0)


# ---------------------------------------------------------------------------- item 16
def test_cli_reduce_deeply_nested_json_is_one_line(tmp_path, capsys):
    path = tmp_path / "deep.json"
    path.write_text('{"weights": ' + "[" * 100000 + "]" * 100000 + "}")
    status, out, err = run_cli(capsys, "spatial", "reduce", path, "--method", "west",
                               "--components", "1")
    assert status == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("comotion: error:") and "nested" in lines[0]


def test_cli_count_calls_a_directory_a_directory(tmp_path, capsys):
    status, _, err = run_cli(capsys, "spatial", "count", tmp_path, "--objects", "milk",
                             "--locations", "fridge")
    assert status == 2 and len(err.strip().splitlines()) == 1
    assert "is a directory" in err and "does not exist" not in err


def test_cli_reduce_calls_a_directory_a_directory(tmp_path, capsys):
    status, _, err = run_cli(capsys, "spatial", "reduce", tmp_path, "--method", "west",
                             "--components", "1")
    assert status == 2 and "is a directory" in err


def test_memory_refuses_an_action_no_query_reads():
    memory = ObjectLocationMemory()
    with pytest.raises(UnknownNameError, match=r"action must be one of \['look', 'pickup',"
                                                r" 'putdown'\], got 'place'"):
        memory.observe("milk", "place", [0.0, 0.0, 0.0], np.eye(3) * 1e-4)
    assert memory.keys == ()
    memory.observe("milk", "putdown", [0.0, 0.0, 0.0], np.eye(3) * 1e-4)
    assert memory.query("milk").mixture.n_components == 1
    with pytest.raises(UnknownNameError, match=r"actions must be among .*, got \['place'\]"):
        memory.query("milk", actions=("place",))


def test_cli_reduce_still_reads_a_plain_mixture(tmp_path, capsys):
    path = tmp_path / "m.json"
    path.write_text(json.dumps(_scaled(1.0, 2).to_dict()))
    status, out, _ = run_cli(capsys, "spatial", "reduce", path, "--method", "west",
                             "--components", "2", "--json")
    assert status == 0
    assert len(json.loads(out)["weights"]) == 2

"""K-stats: the sweep's result does not depend on where its runs execute."""

import pytest

from comotion.experiments import run_experiment

OVERRIDES = {"runs": 4, "learning_rates": [0.2, 0.8], "max_trials": 40}


def measured(**extra):
    record = run_experiment("K-stats", quick=True, overrides={**OVERRIDES, **extra.pop(
        "overrides", {})}, **extra)
    return record


@pytest.mark.slow
def test_quick_k_stats_holds_and_is_the_same_on_1_and_2_workers():
    one = measured(overrides={"workers": 1})
    two = measured(overrides={"workers": 2})
    assert one.holds, [c["name"] for c in one.metrics["checks"] if not c["holds"]]
    assert one.metrics["measured"]["table"] == two.metrics["measured"]["table"]
    assert one.metrics["measured"]["runs"] == two.metrics["measured"]["runs"]
    table = one.metrics["measured"]["table"]
    assert table[1]["mean_trials"] < table[0]["mean_trials"]


def test_k_stats_on_a_dask_cluster_matches_local():
    distributed = pytest.importorskip("distributed")
    local = measured(overrides={"workers": 1})
    with distributed.LocalCluster(n_workers=2, processes=False, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        remote = measured(scheduler=cluster.scheduler_address)
    assert remote.metrics["measured"]["workers"] == "dask"
    assert remote.metrics["measured"]["table"] == local.metrics["measured"]["table"]
    assert remote.metrics["measured"]["runs"] == local.metrics["measured"]["runs"]

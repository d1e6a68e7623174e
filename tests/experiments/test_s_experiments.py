"""S experiments in their quick form: measured values are computed and the checks are honest."""

import pytest

from comotion.experiments import get_experiment, run_experiment


def test_s_fig6_7_finds_two_clusters_and_orders_the_fridge_probabilities(tmp_path):
    record = run_experiment("S-fig6-7", quick=True, out_dir=tmp_path)
    measured = record.metrics["measured"]
    checks = {c["name"]: c for c in record.metrics["checks"]}
    assert checks["fraction of explorations giving two clusters at M = 400 mm"]["holds"]
    assert measured["p_fridge_given_fridge_cluster_mean"] > measured[
        "p_fridge_given_table_cluster_mean"]
    # every pooled probability is a mean of Table I entries, so it is within their range
    assert 0.0 <= measured["p_fridge_given_table_cluster_mean"] <= 0.6064
    assert checks["P(fridge|fridge cluster) > P(fridge|table cluster), fraction of runs"]["holds"]
    assert checks["mean P(fridge | O2 = table cluster)"]["holds"]
    # the fridge cluster pools below the paper's 0.53: a fridge holding beer, dough, juice and
    # milk equally often pools to 0.49, and the chosen placement also puts some table objects
    # in it; the notes say so and the record does not reproduce
    fridge = checks["mean P(fridge | O1 = fridge cluster)"]
    reported = get_experiment("S-fig6-7").reported
    assert fridge["reported"] == reported["p_fridge_given_O1_fridge_cluster"] == 0.53
    assert (checks["mean P(fridge | O2 = table cluster)"]["reported"]
            == reported["p_fridge_given_O2_table_cluster"])
    assert not fridge["holds"]
    assert fridge["measured"] < 0.49
    assert not record.holds
    assert "placement" in record.metrics["notes"] and "0.49" in record.metrics["notes"]
    assert (tmp_path / "S-fig6-7" / "fig7_clusters.png").is_file()
    control = measured["control_label_independent"]
    gap = (measured["p_fridge_given_fridge_cluster_mean"]
           - measured["p_fridge_given_table_cluster_mean"])
    assert gap > (control["p_fridge_given_fridge_cluster_mean"]
                  - control["p_fridge_given_table_cluster_mean"])


@pytest.mark.quick_experiment("S-table2")
def test_s_table2_recovers_the_planted_counts(quick_record):
    record = quick_record("S-table2")
    assert record.holds, record.metrics["checks"]
    measured = record.metrics["measured"]
    assert measured["lines"] == measured["planted_lines"] == 30000
    assert measured["malformed"] == measured["planted_malformed"] > 0
    assert "synthetic" in record.metrics["notes"]
    assert set(measured["table_synthetic_corpus"]) == set(get_experiment("S-table2").reported)


@pytest.mark.quick_experiment("S-plan")
def test_s_plan_puts_the_milk_in_the_fridge(quick_record):
    record = quick_record("S-plan")
    assert record.holds, record.metrics["checks"]
    plan = record.metrics["measured"]["first_plan"]
    assert plan[0].startswith("pickup milk table") and plan[-1].startswith("putdown milk fridge")

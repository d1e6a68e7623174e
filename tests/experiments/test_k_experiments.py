"""K experiments in their quick form: the claims they check, and what they report."""

import pytest

from comotion.experiments import run_experiment


def failed_checks(record):
    return [c["name"] for c in record.metrics["checks"] if not c["holds"]]


@pytest.mark.parametrize("experiment_id", ["K-stab", "K-fig1"])
def test_quick_reproduction_holds(experiment_id, tmp_path):
    record = run_experiment(experiment_id, quick=True, out_dir=tmp_path)
    assert record.holds, failed_checks(record)
    assert (tmp_path / experiment_id / "metrics.json").exists()
    assert record.metrics["figures"]
    if experiment_id == "K-fig1":
        assert_k_fig1_learns_in_about_the_papers_8_trials(record)


def assert_k_fig1_learns_in_about_the_papers_8_trials(record):
    counts = record.metrics["measured"]["trials_to_learn"]
    assert all(4 <= n <= 16 for n in counts)
    check = {c["name"]: c for c in record.metrics["checks"]}[
        "trials until the weights are stable (larger of P, Q)"]
    assert check["holds"] and check["measured"] == {"P and Q": max(counts)}


@pytest.mark.quick_experiment("K-fig2")
def test_k_fig2_avoids_and_swaps_roles_but_learns_far_faster_than_the_paper(quick_record):
    record = quick_record("K-fig2")
    measured = record.metrics["measured"]
    assert measured["free_after_touched"] == [False, False]
    assert measured["master_slave_after_touched"][1] is True
    assert measured["master_slave_weights"][0] == 0.0
    checks = {c["name"]: c for c in record.metrics["checks"]}
    count = checks.pop("free roles: trials until the weights are stable")
    assert all(c["holds"] for c in checks.values()), [n for n, c in checks.items()
                                                       if not c["holds"]]
    # a count below half the paper's 16 (P) / 17 (Q) does not reproduce it
    assert count["reported"] == {"P": 16, "Q": 17}
    assert not count["holds"]
    assert all(n < 8 for n in measured["free_trials_to_learn"])
    assert not record.holds
    assert "Trial count does not reproduce" in record.metrics["notes"]
    assert "geometry" in record.metrics["notes"]


@pytest.mark.quick_experiment("K-fig3")
def test_k_fig3_learns_and_avoids_but_not_on_every_axis_nor_in_the_papers_trials(quick_record):
    record = quick_record("K-fig3")
    checks = {c["name"]: c for c in record.metrics["checks"]}
    for name in ("learning converges", "no touch after learning",
                 "mean |F^S| after learning / control"):
        assert checks[name]["holds"], name
    measured = record.metrics["measured"]
    learned = measured["coordinates_with_learned_weight"]
    # both agents learn along y, where the obstacles push; z stays unlearned (see the notes)
    assert learned[0][1] and learned[1][1]
    assert not learned[0][2] and not learned[1][2]
    assert not checks["weights learned on all three coordinates"]["holds"]
    # P meets its obstacle early and stays inhibited for most of the trial
    assert measured["fraction_of_control_trial_not_inhibited"][0] < 0.5
    assert "inhibited" in record.metrics["notes"]
    # far fewer trials than the paper's 17 (P) / 9 (Q): outside a factor of 2
    count = checks["trials until the weights are stable"]
    assert not count["holds"] and count["measured"]["P"] < 17 / 2
    assert "Trial count does not reproduce" in record.metrics["notes"]

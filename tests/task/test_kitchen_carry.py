"""The kitchen carry's learners: K's Hebbian carry in MuJoCo, its divergence check, the config.

G's ILC carry is pinned by X-kitchen's recorded quick values
(tests/experiments/test_measured_unchanged.py): moving it behind the learner interface must not
change a measured value.
"""

from __future__ import annotations

import re
from dataclasses import replace

import numpy as np
import pytest

from comotion import ConvergenceError, InvalidInputError, SafetyError
from comotion.sim.mujoco import MujocoPlant
from comotion.tasks.kitchen import (
    CarryPath,
    HebbianCarry,
    ILCCarry,
    KitchenConfig,
    KitchenEpisodes,
    run_carry,
)

QUICK = KitchenConfig(carry_s=2.0, move_probability=0.0, carry_learner="hebbian")


def carry_rms(log: dict[str, np.ndarray]) -> float:
    """RMS of the arms' x-y wrist forces over one carry, N (X-kitchen's measure)."""
    return float(np.sqrt(np.mean(np.linalg.norm(log["force"][:, :, :2], axis=2) ** 2)))


def carries(config: KitchenConfig, n: int, seed: int = 1) -> tuple[list[float], KitchenEpisodes]:
    """``n`` carries of the kitchen's own carry learner with its person, RMS force of each."""
    rng = np.random.default_rng(seed)
    person = KitchenEpisodes.make_person(config, rng)
    runner = KitchenEpisodes(config, rng, plant=MujocoPlant("kitchen", person=person),
                             person=person)
    return [carry_rms(run_carry(runner.carry, runner.plant)) for _ in range(n)], runner


def test_the_kitchen_picks_the_configured_carry_learner():
    assert isinstance(KitchenEpisodes(QUICK, np.random.default_rng(0)).carry, HebbianCarry)
    ilc = KitchenEpisodes(KitchenConfig(carry_s=2.0), np.random.default_rng(0)).carry
    assert isinstance(ilc, ILCCarry)


@pytest.mark.slow
def test_hebbian_carry_learns_to_yield_to_the_person_and_lowers_the_force():
    learned, runner = carries(QUICK, 3)
    passive, _ = carries(replace(QUICK, learn_coupling=False), 3)
    weights = np.array(runner.carry.weights_)
    # the person pulls the tray towards +x and +y: rho grows positive, the robot yields more
    assert np.all(weights[-1] > 0.0) and np.all(np.diff(weights, axis=0) >= 0.0)
    assert runner.carry.status_ == "learning" and all(runner.carry.displaced_)
    # same person draws in both runs: learning lowers the force below the passive robot's,
    # and below its own first carry
    assert learned[-1] < 0.8 * passive[-1]
    assert learned[-1] < 0.8 * learned[0]
    # without learning the weights stay zero and the force does not fall
    assert passive[-1] > 0.9 * passive[0]


def test_a_lighter_agent_than_chosen_oscillates_with_the_tray():
    """Why hebbian_mass is 30: at m = 10 the passive yield F^S / m alone (no learning) rings
    with the tray's inertia and the person, far above the force of the chosen mass."""
    chosen, runner = carries(replace(QUICK, learn_coupling=False), 1)
    light = HebbianCarry(runner.carry.path, mass=10.0, learning_rate=0.0, n_weights=30)
    log = run_carry(light, runner.plant)
    assert carry_rms(log) > 3.0 * chosen[0]
    assert np.max(np.linalg.norm(log["force"][:, :, :2], axis=2)) > QUICK.force_limit


def test_diverging_hebbian_weights_are_detected_restored_and_stop_learning():
    _, runner = carries(QUICK, 1)
    carry = runner.carry
    before = carry.agent.rho_.copy()
    carry.weight_limit = float(np.max(before)) * 1.01  # the next carry's learning passes it
    with pytest.raises(ConvergenceError, match=r"learning diverged at sample \d+: interaction"
                       r" weights reached .* > "):
        run_carry(carry, runner.plant)
    assert carry.status_ == "diverged" and "learning diverged" in carry.diverged_message_
    np.testing.assert_array_equal(carry.agent.rho_, before)
    # a further carry runs without learning: the weights stay where they were
    run_carry(carry, runner.plant)
    np.testing.assert_array_equal(carry.agent.rho_, before)


def test_a_carry_beyond_the_force_limit_is_not_learned_from_and_stops_learning():
    _, runner = carries(QUICK, 1)
    learned = runner.carry.agent.rho_.copy()
    carry = HebbianCarry(runner.carry.path, mass=QUICK.hebbian_mass,
                         learning_rate=QUICK.hebbian_rate, n_weights=QUICK.n_weights,
                         force_limit=1.0)
    log = run_carry(carry, runner.plant)  # the carry's measurements stand
    assert np.max(np.linalg.norm(log["force"][:, :, :2], axis=2)) > 1.0
    assert re.fullmatch(r"learning diverged: the carry's peak x-y wrist force \d+\.\d N"
                        r" exceeded 1 N \(an unstable interaction\)", carry.diverged_message_)
    assert carry.status_ == "diverged" and carry.weights_ == [pytest.approx([0.0, 0.0])]
    np.testing.assert_array_equal(carry.agent.rho_, 0.0)
    assert np.all(learned > 0.0)  # the same carry within the limit does learn


class RefusingPlant:
    """A plant that refuses the command of sample ``at`` (a safety stop)."""

    def __init__(self, plant, at: int) -> None:
        self.plant, self.at, self.n = plant, at, 0

    def reset(self, start):
        self.n = 0
        return self.plant.reset(start)

    def step(self, command):
        self.n += 1
        if self.n == self.at:
            raise SafetyError("refused")
        return self.plant.step(command)


def test_a_carry_the_plant_stops_is_not_learned_from():
    _, runner = carries(QUICK, 1)
    before = runner.carry.agent.rho_.copy()
    with pytest.raises(SafetyError, match="^refused$"):
        run_carry(runner.carry, RefusingPlant(runner.plant, 300))
    np.testing.assert_array_equal(runner.carry.agent.rho_, before)
    assert runner.carry.status_ == "learning" and len(runner.carry.weights_) == 2
    # the next carry learns again from where the last finished carry left off
    run_carry(runner.carry, runner.plant)
    assert np.all(runner.carry.agent.rho_ > before)


def test_a_diverging_carry_fails_the_handover_step_and_the_executive_recovers():
    runner = KitchenEpisodes(QUICK, np.random.default_rng(3))
    runner.carry.weight_limit = 1e-6
    episode = runner.run_episode(move_milk=False)
    handovers = [s.outcome for s in episode.result.steps if s.call.step.action == "handover"]
    assert [o.failure for o in handovers] == ["learner_diverged", None]
    assert "learning diverged" in handovers[0].message
    assert episode.result.status == "success" and episode.result.replans >= 1
    assert runner.carry.status_ == "diverged"
    np.testing.assert_array_equal(runner.carry.agent.rho_, 0.0)


def test_a_carry_the_plant_refuses_fails_the_handover_as_a_refused_command():
    runner = KitchenEpisodes(QUICK, np.random.default_rng(3))
    refusing = RefusingPlant(runner.plant, 300)
    refusing.reset = runner.plant.reset  # counts on across carries: refuses once, in the first
    runner.plant = refusing
    episode = runner.run_episode(move_milk=False)
    handovers = [s.outcome for s in episode.result.steps if s.call.step.action == "handover"]
    assert [o.failure for o in handovers] == ["command_refused", None]
    assert handovers[0].message == "carry stopped: refused"
    assert episode.result.status == "success" and episode.result.replans >= 1


def test_hebbian_carry_refuses_a_path_that_does_not_move_the_tools_together():
    T = np.arange(5) * 0.005
    positions = np.zeros((5, 2, 3))
    positions[:, 0, 0] = np.linspace(0.0, 0.1, 5)
    with pytest.raises(InvalidInputError, match=r"^path must move both tools by the same"
                       r" displacement \(a rigid tray\)$"):
        HebbianCarry(CarryPath(T, positions), mass=30.0, learning_rate=1e-5, n_weights=3)


@pytest.mark.parametrize(("field", "value", "message"), [
    ("carry_learner", "pid", "carry_learner must be one of 'ilc', 'hebbian', got 'pid'"),
    ("hebbian_mass", 0.0, "hebbian_mass must be a number > 0, got 0.0"),
    ("hebbian_rate", -1e-5, "hebbian_rate must be a number >= 0, got -1e-05"),
])
def test_kitchen_config_validates_the_carry_learner_fields(field, value, message):
    with pytest.raises(InvalidInputError) as error:
        KitchenConfig(**{field: value})
    assert str(error.value) == message


def test_x_kitchen_notes_say_when_k_diverged_or_did_not_lower_the_force():
    from comotion.experiments.x_kitchen import _hebbian_note

    ilc = {"wrench_rms_N": [5.0, 3.0, 1.0, float("nan")]}
    hebbian = {"wrench_rms_N": [5.0, 5.5, 6.0, float("nan")],
               "learning_status": "learning", "diverged_message": None,
               "displaced_per_episode": [True, True, False],
               "learning_stops_below_net_force_N": 4.2}
    note = _hebbian_note(ilc, hebbian)
    # episode 4 carried nothing (nan): the last carry is episode 3's
    assert "G's ILC 5.00 N in episode 1, 1.00 N in episode 3 (ratio 0.20)" in note
    assert "K's learning did not reduce the force here." in note
    assert "K ends above the ILC's 1.00 N in episode 3. Why:" in note
    assert "D stayed quiet in carries [3]." in note
    diverged = {**hebbian, "learning_status": "diverged",
                "diverged_message": "learning diverged at sample 7: interaction weights"}
    assert note.startswith(_hebbian_note(ilc, diverged).split(" K's weights")[0])
    assert ("K's weights diverged and were restored: learning diverged at sample 7"
            in _hebbian_note(ilc, diverged))

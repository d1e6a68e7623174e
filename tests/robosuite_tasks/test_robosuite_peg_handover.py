"""The TwoArmPegInHole and TwoArmHandover skills: one episode each through the CLI, the contact
wrenches on the objects robosuite fixes to the hands, and the half-screw split of a motion."""

import json

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from comotion.cli import main
from comotion.tasks.robosuite import HeldObjectWrenches, PegInHoleParameters, PegInHoleSkill
from comotion.tasks.robosuite._frames import frame, half_screw, inverse

robosuite = pytest.mark.robosuite


def _summary(capsys, argv):
    status = main(argv)
    captured = capsys.readouterr()
    assert status == 0, captured.err
    return json.loads(captured.out.strip().splitlines()[-1])


@robosuite
@pytest.mark.parametrize("task", ["TwoArmPegInHole", "TwoArmHandover"])
def test_one_cli_episode_succeeds_by_robosuites_own_check(capsys, task):
    summary = _summary(capsys, ["robosuite", "run", task, "--episodes", "1", "--seed", "3",
                                "--json"])
    assert summary["task"] == task
    assert summary["episodes"] == 1
    row = summary["rows"][0]
    assert row["success"] is True
    assert row["reward"] > 0.0  # robosuite pays only once the peg is in / arm 1 holds alone
    assert summary["success_rate"] == 1.0


@robosuite
def test_an_unknown_learner_exits_2_naming_the_valid_ones(capsys):
    status = main(["robosuite", "run", "TwoArmHandover", "--episodes", "1", "--learner",
                   "hebbian"])
    err = capsys.readouterr().err
    assert status == 2
    assert "unknown learner 'hebbian'; valid learners: none, coupled, ilc" in err
    assert "Traceback" not in err


@robosuite
def test_the_wrist_sensor_misses_the_peg_and_the_contact_wrench_sees_it():
    """A peg aimed 5 cm off the hole hits the plate: the wrist sensors read (almost) nothing
    of it, the contact wrenches on peg and plate are equal and opposite (Newton's third law)
    and push the peg back against its insertion."""
    from comotion.sim.robosuite import RobosuitePlant

    plant = RobosuitePlant("TwoArmPegInHole", ("Panda", "Panda"), configuration="parallel",
                           seed=5)
    seen: list[tuple[np.ndarray, np.ndarray]] = []
    original = HeldObjectWrenches._with_contacts

    def spy(self, m):
        out = original(self, m)
        seen.append((np.array(m.force), np.array(out.force)))
        return out

    skill = PegInHoleSkill("none", plant.dt, seed=0, parameters=PegInHoleParameters(
        hole_noise_m=0.0, hole_tilt_rad=0.0, hole_bias_m=(0.0, 0.05, 0.0)))
    HeldObjectWrenches._with_contacts = spy
    try:
        skill.run_episode(plant)
    finally:
        HeldObjectWrenches._with_contacts = original
        plant.close()
    wrist = np.array([w for w, _ in seen])
    total = np.array([t for _, t in seen])
    contact = total - wrist
    hardest = int(np.argmax(np.linalg.norm(contact[:, 0], axis=1)))
    assert np.linalg.norm(contact[hardest, 0]) > 5.0
    np.testing.assert_allclose(contact[hardest, 0], -contact[hardest, 1], atol=1e-6)
    assert np.linalg.norm(wrist[hardest, 0]) < 0.1 * np.linalg.norm(contact[hardest, 0])


@pytest.mark.parametrize("seed", range(5))
def test_half_screw_applied_twice_is_the_motion(seed):
    rng = np.random.default_rng(seed)
    motion = frame(rng.normal(0.0, 0.3, 3), Rotation.from_rotvec(
        rng.uniform(-2.5, 2.5, 3)).as_matrix())
    half = half_screw(motion)
    np.testing.assert_allclose(half @ half, motion, atol=1e-12)
    # the peg moved by half and the plate by its inverse meet in the same relative pose
    peg, plate = frame(rng.normal(size=3), np.eye(3)), frame(rng.normal(size=3), np.eye(3))
    target = motion @ peg
    np.testing.assert_allclose(inverse(inverse(half) @ plate) @ (half @ peg),
                               inverse(plate) @ target, atol=1e-12)


class _Boxed:
    workspace = (np.array([[-0.5, -0.75, 0.8], [-0.5, -0.15, 0.8]]),
                 np.array([[0.5, 0.15, 1.5], [0.5, 0.75, 1.5]]))


def test_a_goal_outside_the_workspace_ends_the_episode_naming_phase_and_arm():
    from comotion.tasks.robosuite import UnreachableGoalError, check_reachable

    inside = np.array([[0.0, -0.3, 1.0, 1, 0, 0, 0], [0.0, 0.3, 1.0, 1, 0, 0, 0]], float)
    check_reachable(_Boxed(), inside, "approach")
    check_reachable(object(), inside + 10.0, "approach")  # a plant without a box: no limit
    outside = inside.copy()
    outside[1, 1] = -0.2  # arm 1 reaching into arm 0's half
    with pytest.raises(UnreachableGoalError, match=r"^lift: goal of arm 1 outside the workspace$"):
        check_reachable(_Boxed(), outside, "lift")


@pytest.mark.parametrize(("make", "message"), [
    (lambda: PegInHoleParameters(hole_bias_m=(0.0, 0.0)),
     "hole_bias_m must have shape (3,), got (2,)"),
    (lambda: PegInHoleParameters(c=-1.0), "c must be a number >= 0, got -1.0"),
])
def test_bad_parameters_are_refused_in_one_line(make, message):
    from comotion import InvalidInputError

    with pytest.raises(InvalidInputError) as error:
        make()
    assert str(error.value) == message

"""The kitchen's milk pickup and putdown by physics (scene kitchen-hand): grasp, carry, release."""

from __future__ import annotations

import numpy as np
import pytest

from comotion.spatial import Grounding
from comotion.tasks.kitchen import KITCHEN_REGIONS, KitchenConfig, KitchenEpisodes, KitchenHand
from comotion.tasks.kitchen._task import _task_episode

GRAVITY = 9.81
MILK_KG = 0.5
MILK_HALF_HEIGHT = 0.05  # m
SHELF_TOPS = (0.48, 0.83, 1.18)  # the fridge's shelves, m
TOLERANCE = 0.025  # the kitchen's grasp tolerance, m
# A resting carton sinks into MuJoCo's soft contact by about 0.1 mm; 1 mm bounds it.
REST_TOLERANCE_M = 1e-3
# Where the milk rests in x-y against the target: the tool tracks its aim within ~5 mm (the
# impedance controller's residual after the approach) and the milk is held where the grasp
# closed, up to the grasp tolerance from the tool tip: 25 mm bounds the sum.
PLACE_TOLERANCE_M = 0.025


@pytest.fixture(scope="module")
def hand() -> KitchenHand:
    return KitchenHand()


@pytest.mark.parametrize(("table", "shelf"), [
    ((0.75, 0.3, 0.75), 1),
    ((1.15, -0.45, 0.75), 0),  # the far side of the table: the platform drives there
    ((0.9, 0.0, 0.75), 2),
])
def test_the_milk_goes_from_the_table_onto_a_shelf(hand: KitchenHand, table: tuple[float, ...],
                                                   shelf: int) -> None:
    true = np.array(table)
    picked = hand.pick(true, true, TOLERANCE)
    assert picked.grasped and picked.error < 0.01 and picked.message == ""
    # held still for 1 s (the impedance settles the added load within it), the wrist carries
    # the milk's weight (2 %: the arm's residual motion)
    for _ in range(200):
        measurement = hand.plant.step(hand.plant.target)
    assert measurement.force[0, 2] == pytest.approx(-MILK_KG * GRAVITY, rel=0.02)
    target = np.array([1.55, -0.9, SHELF_TOPS[shelf] + MILK_HALF_HEIGHT])
    rest = hand.place(target)
    assert abs(rest[2] - target[2]) < REST_TOLERANCE_M  # on the shelf, not in it
    assert np.linalg.norm(rest[:2] - target[:2]) < PLACE_TOLERANCE_M
    assert KITCHEN_REGIONS["fridge"].contains(rest)
    assert not hand.holding and hand.plant.measure().extra["grasps_closed"] == ()
    assert abs(hand.plant.measure().force[0, 2]) < 0.5  # released: no weight on the wrist


def test_a_putdown_in_front_of_the_fridge_falls_to_the_floor(hand: KitchenHand) -> None:
    true = np.array([0.8, 0.0, 0.75])
    assert hand.pick(true, true, TOLERANCE).grasped
    rest = hand.place(np.array([1.2, -0.9, 0.88]))  # 10 cm before the shelves' front edge
    assert rest[2] == pytest.approx(MILK_HALF_HEIGHT, abs=REST_TOLERANCE_M)  # on the floor
    assert not KITCHEN_REGIONS["fridge"].contains(rest)


def test_a_grasp_aimed_beside_the_milk_is_refused(hand: KitchenHand) -> None:
    true = np.array([0.8, 0.0, 0.75])
    picked = hand.pick(true, true + [0.0, 0.04, 0.0], TOLERANCE)
    assert not picked.grasped and picked.error > TOLERANCE
    assert picked.message == (
        f"grasp 'milk': the tool tip of arm 'hand' is {1e3 * picked.error:.1f} mm from site "
        "'milk_grasp' of 'milk', farther than the grasp tolerance 25.0 mm")
    assert not hand.holding
    # the milk still stands where it stood
    standing = hand.plant.object_pose("milk")[0] + hand.drive
    np.testing.assert_allclose(standing, true, atol=REST_TOLERANCE_M)
    with pytest.raises(ValueError, match="^the hand holds no milk to put down$"):
        hand.place(np.array([1.55, -0.9, 0.88]))


def test_an_episode_whose_putdown_misses_the_shelves_fails_as_misplaced(monkeypatch) -> None:
    runner = KitchenEpisodes(KitchenConfig(carry_s=2.0, move_probability=0.0),
                             np.random.default_rng(3))
    original = Grounding.sample_position

    def in_front_of_the_fridge(self: Grounding, symbol: str, rng: np.random.Generator
                               ) -> np.ndarray:
        drawn = original(self, symbol, rng)
        return np.array([1.22, drawn[1], drawn[2]]) if symbol == "fridge" else drawn

    monkeypatch.setattr(Grounding, "sample_position", in_front_of_the_fridge)
    episode = runner.run_episode(move_milk=False)
    assert episode.result.status == "success"  # the executive believes it
    assert not episode.success  # the true pose says no: the milk fell to the floor
    assert episode.milk_position[2] < 0.1
    assert _task_episode(episode).failure == "misplaced"

"""The plant interface that skills and learners drive, whatever executes the commands.

The contract itself lives in :mod:`comotion.plant` (a seam the science subpackages and the robot
loop may both import); :mod:`comotion.sim` re-exports it beside the plants that implement it.
"""

from __future__ import annotations

from ..plant import (
    BoundedPlant,
    Measurement,
    Plant,
    PlantContractError,
    PosePlant,
    check_plant,
    plant_workspace,
    takes_poses,
)

__all__ = ["BoundedPlant", "Measurement", "Plant", "PlantContractError", "PosePlant",
           "check_plant", "plant_workspace", "takes_poses"]

"""Plants that execute skills: ideal simulations of the papers and MuJoCo physics.

:class:`Plant` is the interface every plant implements, with its declared capabilities
:class:`BoundedPlant` (a workspace box) and :class:`PosePlant` (pose targets);
:class:`Measurement` is what a plant returns each control period; :func:`check_plant` checks a
plant (your driver) against the contract. All of them are defined in :mod:`comotion.plant`.
"""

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

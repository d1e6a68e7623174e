"""Importing comotion leaves robosuite alone; without robosuite the plant says how to get it."""

import pytest

from comotion.sim.robosuite import UNAVAILABLE_MESSAGE, RobosuitePlant, RobosuiteUnavailableError


def test_importing_comotion_does_not_import_robosuite():
    import subprocess
    import sys

    code = ("import sys, comotion, comotion.sim, comotion.sim.robosuite; "
            "print('robosuite' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True)
    assert done.stdout.strip() == "False"


@pytest.mark.no_robosuite
def test_without_robosuite_the_plant_says_how_to_get_it():
    with pytest.raises(RobosuiteUnavailableError) as error:
        RobosuitePlant()
    assert str(error.value) == UNAVAILABLE_MESSAGE
    assert "make .venv-robosuite" in UNAVAILABLE_MESSAGE

"""robosuite's tests run in .venv-robosuite (make test runs them there); elsewhere every test
marked ``robosuite`` skips with one reason, and those marked ``no_robosuite`` (what the main
venv does without robosuite) skip inside .venv-robosuite."""

import pytest

from comotion.sim.robosuite import robosuite_available

NOT_INSTALLED = "robosuite not installed (make .venv-robosuite runs these tests there)"
INSTALLED = "robosuite is installed here (the main venv checks what happens without it)"


def pytest_collection_modifyitems(config, items) -> None:
    available = robosuite_available()
    for item in items:
        if "no_robosuite" in item.keywords:
            if available:
                item.add_marker(pytest.mark.skip(reason=INSTALLED))
        elif "robosuite" in item.keywords and not available:
            item.add_marker(pytest.mark.skip(reason=NOT_INSTALLED))

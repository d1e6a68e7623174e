"""Fixtures of the executive tests; the fakes they build are in ``task_fakes``."""

import pytest
from task_fakes import FRIDGE, TABLE, FakeKitchen, explored_memory

from comotion.spatial import CommonSense, ObjectLocationMemory
from comotion.task import Executive
from comotion.tasks.kitchen import kitchen_executive


@pytest.fixture
def memory() -> ObjectLocationMemory:
    return explored_memory()


@pytest.fixture
def kitchen() -> FakeKitchen:
    """Milk left on the table, beer and juice in the fridge, bread and cup on the table."""
    return FakeKitchen({
        "milk": TABLE + [0.1, 0.1, 0.0],
        "beer": FRIDGE + [0.0, 0.1, 0.0],
        "juice": FRIDGE + [0.1, -0.1, 0.0],
        "bread": TABLE + [-0.2, 0.0, 0.0],
        "cup": TABLE + [0.2, -0.1, 0.0],
    })


@pytest.fixture
def executive(memory: ObjectLocationMemory, kitchen: FakeKitchen) -> Executive:
    return kitchen_executive(kitchen.table(), memory, CommonSense.table_i())

"""The built-in tasks, one package each (:mod:`comotion.tasks.kitchen`).

Each registers a :class:`comotion.task.Task` under the entry-point group ``comotion.tasks``
(``pyproject.toml``); a task from any other installed package registers the same way.
"""

"""What a saved skill is, on one screen, and a picture of it (``comotion skill show``)."""

from __future__ import annotations

import io
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._errors import InvalidInputError
from .._fileio import atomic_write_bytes
from ..coupling import CooperativeDMP, CooperativePoseDMP, CouplingILC
from ..dmp import DMP, CartesianDMP, TimeDMP

__all__ = ["plot_skill", "skill_summary"]

_Movement = DMP | CartesianDMP | TimeDMP


def _movement(dmp: _Movement) -> dict[str, Any]:
    return {"kind": type(dmp).__name__, "n_dims": dmp.n_dims,
            "execution_time": dmp.execution_time_, "dt": dmp.dt_,
            "n_weights_per_dim": dmp.n_weights_per_dim,
            "start": dmp.start_y.tolist(), "goal": dmp.goal_y.tolist(),
            "weight_norms": np.linalg.norm(dmp.weights, axis=1).tolist()}


def _source(source: Any) -> dict[str, Any]:
    return {"kind": type(source).__name__,
            **{k: (v.tolist() if isinstance(v, np.ndarray) else v)
               for k, v in source.to_dict().items()}}


def _cooperative(coupled: CooperativeDMP) -> dict[str, Any]:
    summary: dict[str, Any] = {
        "kind": type(coupled).__name__, "n_agents": coupled.n_agents,
        "coupling": _source(coupled.source),
        "c": coupled.c_translation if isinstance(coupled, CooperativePoseDMP) else coupled.c,
        "c2": coupled.c2, "leader_follower": list(coupled.leader_follower),
        "desired_force": coupled.desired_force.tolist(),
        "epoch_time": coupled.epoch_time,
        "learned": {"n_dims": coupled.learned.n_dims, "n_basis": coupled.learned.n_basis,
                    "weight_norm": float(np.linalg.norm(coupled.learned.weights_))},
        "agents": [_movement(dmp) for dmp in coupled.dmps],
    }
    if isinstance(coupled, CooperativePoseDMP):
        summary["c_rotation"] = coupled.c_rotation
    return summary


def skill_summary(skill: Any, metadata: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """A JSON-able summary of any saved skill: its kind and what it moves.

    A DMP, CartesianDMP or TimeDMP: DOFs, execution time, period, weights, start and goal;
    with ``metadata`` of ``comotion skill imitate``, the columns, units and the trim (the
    skill's t = 0 on the demonstration's clock). A CouplingILC or cooperative skill: the
    coupling (source and gains), the ILC's Q, L and epochs learned, the learned term and each
    agent's movement. A bundle (mapping): each entry's summary.
    """
    metadata = dict(metadata or {})
    if isinstance(skill, Mapping):
        return {"kind": "bundle", "entries": {str(k): skill_summary(v)
                                              for k, v in skill.items()}}
    if isinstance(skill, CouplingILC):
        return {"kind": "CouplingILC", "q": skill.q, "l": skill.l,
                "epochs_learned": skill.n_epochs_, "coupled": _cooperative(skill.coupled)}
    if isinstance(skill, CooperativeDMP):
        return _cooperative(skill)
    if isinstance(skill, (DMP, CartesianDMP, TimeDMP)):
        summary = _movement(skill)
        for key in ("columns", "units", "source", "smoothing", "trimmed",
                    "trimmed_start_s", "trimmed_end_s"):
            if key in metadata:
                summary[key] = metadata[key]
        return summary
    state = skill.to_dict() if hasattr(skill, "to_dict") else {}
    return {"kind": type(skill).__name__, "fields": sorted(state)}


def _rollouts(skill: Any) -> list[tuple[str, NDArray[np.float64], NDArray[np.float64]]]:
    """(label, T, Y) of every movement a skill holds, each a fresh copy rolled out."""
    if isinstance(skill, Mapping):
        return [r for key, value in skill.items() for r in
                [(f"{key}: {label}", T, Y) for label, T, Y in _rollouts(value)]]
    if isinstance(skill, CouplingILC):
        skill = skill.coupled
    if isinstance(skill, CooperativeDMP):
        return [(f"agent {i + 1}", *type(d).from_dict(d.to_dict()).open_loop())
                for i, d in enumerate(skill.dmps)]
    if isinstance(skill, (DMP, CartesianDMP, TimeDMP)):
        return [(type(skill).__name__, *type(skill).from_dict(skill.to_dict()).open_loop())]
    raise InvalidInputError(f"skill must hold a DMP, CartesianDMP, TimeDMP or cooperative"
                            f" skill to plot, got {type(skill).__name__}")


def plot_skill(skill: Any, path: str | os.PathLike[str]) -> Path:
    """Write a PNG of a skill's open-loop rollouts: positions over time (and a pose's
    quaternion components), one row per movement; a CouplingILC's learned term below."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if Path(path).suffix.lower() != ".png":
        raise InvalidInputError(f"the plot must be a .png file, got {str(path)!r}")
    rollouts = _rollouts(skill)
    learned = skill.coupled.learned if isinstance(skill, CouplingILC) else None
    rows = len(rollouts) + (learned is not None)
    fig, axes = plt.subplots(rows, 1, figsize=(7.0, 2.6 * rows), squeeze=False)
    for ax, (label, T, Y) in zip(axes[:, 0], rollouts, strict=False):
        names = ("x", "y", "z", "qw", "qx", "qy", "qz") if Y.shape[1] == 7 else [
            f"y{d}" for d in range(Y.shape[1])]
        for d in range(Y.shape[1]):
            ax.plot(T, Y[:, d], label=names[d], linestyle="-" if d < 3 else ":")
        ax.set_title(label)
        ax.set_xlabel("t [s]")
        ax.legend(fontsize="small", ncol=min(7, Y.shape[1]))
    if learned is not None:
        ax = axes[-1, 0]
        t = np.linspace(0.0, learned.duration, 200)
        ax.plot(t, learned.value(np.exp(-learned.alpha_x * t / learned.duration)))
        ax.set_title(f"learned coupling term F_c ({skill.n_epochs_} epochs)")
        ax.set_xlabel("t [s]")
    fig.set_layout_engine("constrained")
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=100)
    plt.close(fig)
    return atomic_write_bytes(path, buffer.getvalue())

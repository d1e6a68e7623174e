"""Interaction learning between spring-coupled agents (Kulvicius et al. 2013, K2-K4).

Two (or N) point agents of mass m, each driven by its own time-based DMP
(:class:`comotion.dmp.TimeDMP`), coupled by springs (K2); touch and vision obstacle sensors
produce the filtered avoidance term u^A, a displacement sensor D (with threshold and the
inhibition eta) and a force sensor F produce the filtered interactive term u^I = filter(rho F),
and the weights rho learn by ``d rho / dt = mu D F`` trial after trial (K3, K4).

Units: time is the DMPs' own unit. The K paper's gains (alpha = 0.75, a = 0.98, k = 0.95) are
per sample, so its experiments use ``dt = 1`` and time in samples (a 5 s trial at 200 Hz is
T = 1000); lengths are in cm, masses 1, forces in the paper's N (k in N/cm).

Two corrections of the seed text (readings R2 and R3, docs/papers.md): the vision signal rises as
an obstacle comes closer, ``A_V = 1 - delta / Theta_V`` inside the visual field (the text's
``delta / Theta_V`` would jump to full strength at the field's edge and weaken on approach,
against "gradually rising vision signal"), and Theta_D is a dead zone: D is non-zero only where
``|y_a - y_p| > Theta_D`` ("to compensate for tracking errors"; with ``<`` no large
displacement would ever be learned from).

Public API: :class:`Spring`, :class:`Sphere`, :class:`Box`, :class:`SensorSettings`,
:class:`InteractiveAgent` (per-step, for any plant), :class:`CoupledAgents` (whole trials,
compiled), :class:`Trial`, :func:`learn_interaction`, :class:`LearningResult`, and the signal
functions.
"""

from ._agent import AgentSignals, InteractiveAgent
from ._geometry import Box, Obstacle, Sphere, Spring
from ._learning import LearningResult, hebbian_step, learn_interaction
from ._sensors import (
    SensorSettings,
    displacement_signal,
    filtered,
    force_signal,
    inhibition,
    touch_signal,
    vision_signal,
)
from ._system import CoupledAgents, Trial

__all__ = [
    "AgentSignals",
    "Box",
    "CoupledAgents",
    "InteractiveAgent",
    "LearningResult",
    "Obstacle",
    "SensorSettings",
    "Sphere",
    "Spring",
    "Trial",
    "displacement_signal",
    "filtered",
    "force_signal",
    "hebbian_step",
    "inhibition",
    "learn_interaction",
    "touch_signal",
    "vision_signal",
]

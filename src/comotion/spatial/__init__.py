"""Grounded spatial symbols (paper section S).

Mixtures, memory, reduction, ontology, corpus counting, common sense, grounding, planning.
"""

from ._commonsense import DEFAULT_SYNONYMS, CommonSense, canonical_synonyms
from ._corpus import CorpusCounts, count_corpus, parse_arcs_line
from ._exploration import KITCHEN_REGIONS, Observation, Region, simulate_exploration
from ._grounding import (
    DEFAULT_MAX_MAHALANOBIS,
    LEFTOVER_LEAD,
    Grounding,
    ground,
    linear_opinion_pool,
)
from ._memory import ACTIONS, SUPPORT_ACTIONS, LabelledMixture, ObjectLocationMemory
from ._mixture import (
    GaussianMixture,
    ReducedMixture,
    gaussian_kl,
    integrated_squared_error,
    kl_divergence,
    moment_merge,
)
from ._ontology import Ontology
from ._planning import (
    ParameterisedAction,
    PlanStep,
    kitchen_domain,
    parameterise,
    plan,
    solve,
    world_state,
)
from ._reduction import METHODS, SupportSurfaces, cluster_deviation, reduce
from ._synthetic import SyntheticCorpus, write_synthetic_arcs

__all__ = [
    "ACTIONS",
    "DEFAULT_MAX_MAHALANOBIS",
    "DEFAULT_SYNONYMS",
    "KITCHEN_REGIONS",
    "LEFTOVER_LEAD",
    "METHODS",
    "SUPPORT_ACTIONS",
    "CommonSense",
    "CorpusCounts",
    "GaussianMixture",
    "Grounding",
    "LabelledMixture",
    "ObjectLocationMemory",
    "Observation",
    "Ontology",
    "ParameterisedAction",
    "PlanStep",
    "ReducedMixture",
    "Region",
    "SupportSurfaces",
    "SyntheticCorpus",
    "canonical_synonyms",
    "cluster_deviation",
    "count_corpus",
    "gaussian_kl",
    "ground",
    "integrated_squared_error",
    "kitchen_domain",
    "kl_divergence",
    "linear_opinion_pool",
    "moment_merge",
    "parameterise",
    "parse_arcs_line",
    "plan",
    "reduce",
    "simulate_exploration",
    "solve",
    "world_state",
    "write_synthetic_arcs",
]

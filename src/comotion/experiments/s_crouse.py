"""S-crouse: the standard benchmark of Gaussian-mixture reduction (Crouse et al. 2011).

Crouse, Willett, Pattipati and Svensson (2011), "A look at Gaussian mixture reduction
algorithms", FUSION, compare reduction algorithms on random mixtures of 10 components in 4-D
reduced to 5, by the mean integrated squared error (ISE) between the original and the
reduced mixture over many random mixtures. This experiment runs comotion's three greedy
rules (West, Runnalls, Williams) on that task and reports each mean ISE (closed form,
:func:`comotion.spatial.integrated_squared_error`, weights normalised to 1).

Published means: the only value of the table we could find is Runnalls' 0.0834 over 500
Monte Carlo runs (with GMRC 0.0482, COWA 0.1165 and the brute-force optimum 0.0359, methods
comotion does not implement), quoted from a summary of the paper, not from the paper itself;
the published means of West and Williams were not found, so they are reported as measured
only. The paper's generator of random mixtures is not restated there either: the one below
is chosen (weights uniform, then normalised; means standard normal; covariances
A A^T / n_dims + 0.1 I with A standard normal), so the comparison with 0.0834 is only
indicative and its check has a wide, stated tolerance.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..spatial import METHODS, GaussianMixture, integrated_squared_error, reduce
from . import Check, ExperimentResult, RunContext, register
from ._params import param


@dataclass(frozen=True)
class SCrouseParams:
    """Parameters of S-crouse: how many random mixtures, of what size, reduced to how many."""

    n_mixtures: int = param(500, ge=1, le=100000, unit="mixtures")
    n_components: int = param(10, ge=2, le=1000, unit="components")
    n_dims: int = param(4, ge=1, le=100, unit="dimensions")
    target: int = param(5, ge=1, le=1000, unit="components")


PUBLISHED_MEAN_ISE = {"runnalls": 0.0834}  # Crouse et al. 2011 (via a summary), 500 runs
PUBLISHED_RTOL = 0.5  # the generator of random mixtures is chosen, not the paper's


def random_mixture(n_components: int, n_dims: int, rng: np.random.Generator) -> GaussianMixture:
    """One random test mixture of the benchmark (generator chosen, see the module docs)."""
    weights = rng.uniform(0.0, 1.0, n_components) + 1e-12
    means = rng.standard_normal((n_components, n_dims))
    A = rng.standard_normal((n_components, n_dims, n_dims))
    covariances = A @ A.transpose(0, 2, 1) / n_dims + 0.1 * np.eye(n_dims)
    return GaussianMixture(weights / weights.sum(), means, covariances)


@register(
    "S-crouse",
    title="Mixture reduction benchmark: 10 components in 4-D reduced to 5, mean ISE",
    source="Crouse, Willett, Pattipati, Svensson (2011), FUSION; S2 reduction rules",
    params=SCrouseParams(),
    quick=replace(SCrouseParams(), n_mixtures=60),
    reported={"mean_ise": PUBLISHED_MEAN_ISE, "n_runs": 500},
)
def run(params: SCrouseParams, ctx: RunContext) -> ExperimentResult:
    ise: dict[str, list[float]] = {m: [] for m in METHODS}
    exact_count = True
    for _ in range(params.n_mixtures):
        mixture = random_mixture(params.n_components, params.n_dims, ctx.rng)
        for method in METHODS:
            reduced = reduce(mixture, method, n_components=params.target)
            exact_count &= reduced.n_components == params.target
            ise[method].append(integrated_squared_error(mixture, reduced))
    mean = {m: float(np.mean(v)) for m, v in ise.items()}
    williams_not_worse = float(np.mean(np.array(ise["williams"]) <= np.array(ise["runnalls"])
                                       + 1e-12))
    measured = {
        "mean_ise": mean,
        "std_ise": {m: float(np.std(v)) for m, v in ise.items()},
        "ratio_to_runnalls": {m: mean[m] / mean["runnalls"] for m in METHODS},
        "fraction_williams_at_most_runnalls": williams_not_worse,
    }
    checks = [
        Check.true(f"every reduction returned exactly {params.target} components",
                   exact_count, reported=params.target),
        Check.close("mean ISE of Runnalls beside the published 0.0834", mean["runnalls"],
                    PUBLISHED_MEAN_ISE["runnalls"], rtol=PUBLISHED_RTOL),
        Check.true("Williams (greedy in ISE itself) has the least mean ISE of the three",
                   mean["williams"] <= min(mean["west"], mean["runnalls"]),
                   reported="Williams' rule minimises the ISE at every merge"),
    ]
    return ExperimentResult(measured, checks, notes=(
        "Published mean ISE found only for Runnalls (0.0834, via a summary of Crouse et al."
        " 2011); West's and Williams' published means were not found and are reported as"
        " measured only. The random-mixture generator is chosen (the paper's is not"
        " restated in the sources available), so the Runnalls comparison is indicative"
        f" (tolerance {PUBLISHED_RTOL:.0%})."
    ))

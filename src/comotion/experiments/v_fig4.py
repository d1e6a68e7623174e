"""V-fig4: saliency against localisation uncertainty sigma for task acuities 10 and 30 mm (V2).

The paper plots a univariate uncertainty; the entities here are 3-D, so the covariance is the
isotropic ``sigma^2 I`` and eq 3 gives ``s = max(0, 3 log(sigma / a))`` (three times the
univariate curve, same shape and cut-off). The checks are on the properties the paper states:
zero once sigma reaches a, positive above, logarithmic (concave, slope falling as 1 / sigma),
and the acuity acting as a shift and cut-off.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..gaze import saliency
from . import Check, ExperimentResult, RunContext, register
from ._params import param
from ._plotting import new_figure


@dataclass(frozen=True)
class VFig4Params:
    """Parameters of V-fig4; their meaning and source are in the module docstring."""

    acuities_mm: list[float] = param([10.0, 30.0], gt=0.0, le=1000.0, unit="mm")
    sigma_max_mm: float = param(100.0, gt=0.0, le=10000.0, unit="mm")
    n_sigma: int = param(400, ge=2, le=1000000, unit="samples")


@register("V-fig4", title="Saliency against uncertainty for two task acuities",
          source="V2, Fig. 4", params=VFig4Params(),
    quick=replace(VFig4Params(), n_sigma=100),
          reported={"zero_at_or_below_acuity": True, "shape": "logarithmic above the acuity",
                    "acuities_mm": [10, 30]})
def run(params: VFig4Params, ctx: RunContext) -> ExperimentResult:
    sigmas_mm = np.linspace(0.5, params.sigma_max_mm, params.n_sigma)
    curves = {a: np.array([saliency((s * 1e-3) ** 2 * np.eye(3), a * 1e-3) for s in sigmas_mm])
              for a in params.acuities_mm}
    checks, measured = [], {}
    for a, curve in curves.items():
        below, above = curve[sigmas_mm <= a], curve[sigmas_mm > a]
        slopes = np.diff(above) / np.diff(sigmas_mm[sigmas_mm > a])
        measured[f"a{a:g}mm_max_below_acuity"] = float(below.max(initial=0.0))
        measured[f"a{a:g}mm_min_above_acuity"] = float(above.min(initial=np.inf))
        measured[f"a{a:g}mm_at_sigma_max"] = float(curve[-1])
        checks += [
            Check.at_most(f"a = {a:g} mm: saliency is 0 for sigma <= a", below.max(initial=0.0),
                          0.0, reported=0.0),
            Check.true(f"a = {a:g} mm: saliency > 0 for every sigma > a", bool(np.all(above > 0)),
                       criterion="all samples above the acuity positive"),
            Check.true(f"a = {a:g} mm: concave (slope falls as sigma grows)",
                       bool(np.all(np.diff(slopes) < 0)), reported="logarithmic shape",
                       criterion="slope strictly decreasing"),
        ]
    shift = _shift_between(curves, sigmas_mm, params.acuities_mm)
    if shift is not None:
        measured["shift_between_curves_nats"] = shift
        low, high = params.acuities_mm[:2]
        checks.append(Check.close("acuity shifts the curve by 3 log(a2 / a1) where both > 0",
                                  shift, 3.0 * np.log(high / low), atol=1e-9))
    return ExperimentResult(measured=measured, checks=checks,
                            figures={"saliency": _figure(sigmas_mm, curves)})


def _shift_between(curves: dict[float, np.ndarray], sigmas_mm: np.ndarray,
                   acuities: list[float]) -> float | None:
    if len(acuities) < 2:
        return None
    low, high = acuities[:2]
    both = sigmas_mm > max(low, high)
    if not np.any(both):
        return None
    differences = curves[low][both] - curves[high][both]
    return float(np.median(differences))


def _figure(sigmas_mm: np.ndarray, curves: dict[float, np.ndarray]) -> Any:
    fig, axes = new_figure(1, 1, height_per_row=3.2)
    ax = axes[0, 0]
    for a, curve in curves.items():
        ax.plot(sigmas_mm, curve, label=f"a = {a:g} mm")
        ax.axvline(a, color="0.7", lw=0.8, ls=":")
    ax.set_xlabel("localisation uncertainty sigma [mm]")
    ax.set_ylabel("saliency s [nats]")
    ax.legend()
    return fig

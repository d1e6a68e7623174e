"""G-stab: stability of coupled DMPs and of their coupling-term ILC (G5, eqs 30-43, Fig. 4).

What the paper gives: Q = 0.99, L = 1, c = 0.5 (all its experiments), ck = 100, T <= 500,
g_1 - g_2 = 5, f_1 - f_2 = 0, F_d = 0, c2 = 1 and ck = 0..10000 for Fig. 4. It reports the stable
range L in [0, 2.09] and a maximal asymptotic error norm of 0.062813 N. It does not give
alpha_z, beta_z, tau, c2 (for the ILC), the control period dt, the initial state, nor which norm.

Chosen here (not given): alpha_z = 10, beta_z = 2.5 (alpha_z = 4 beta_z; the search below finds
that beta_z = 2.5 with c = 0.5, k = 200 is what gives the reported error norm), tau = 1 s,
c2 = 1 s (as in Fig. 4), dt = 0.005 s (the 200 Hz control rate of the paper's robots), zero
initial state (the appendix's footnote 1), Phi = alpha_z beta_z (g_1 - g_2) as defined after
(38), the maximum over samples as the "maximal error norm", and the state space as derived in
the appendix (54) rather than the printed (32), whose A[1, 0] disagrees with (54) and with a
simulation (see :mod:`comotion.analysis._coupled`). Fig. 4 uses alpha_z = 48, beta_z = 12,
tau = 1 (chosen).

With the one-sample shift of (37), Q(I - L P) is triangular and its spectral radius is
|Q (1 - L C B1)| whatever T is, so the stable range is [0, (1 + 1/Q) / C B1): the paper's 2.09
pins C B1 to about 0.962. The experiment searches a grid of natural values of the unstated
parameters for sets that give both reported numbers and reports what it finds.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from scipy.optimize import brentq

from ..analysis import (
    MAX_LIFTED_SAMPLES,
    analyse_ilc,
    coupled_stability,
    coupled_state_space,
    coupling_root_locus,
    discretize_zoh,
    exogenous_response,
    ilc_stable_l_range,
    ilc_steady_state_error,
    learning_matrix,
    lifted_plant,
    simulate_ilc,
    spectral_radius,
)
from . import Check, ExperimentResult, RunContext, register
from ._g_stab_search import (
    ERROR_NORMS,
    ERROR_RTOL,
    HI_TOLERANCE,
    PHI_READINGS,
    SEARCH_FORMS,
    SEARCH_GRID,
    SearchOutcome,
    search_unstated,
)
from ._params import param, params_as_dict
from ._plotting import new_figure

REPORTED_HI = 2.09
REPORTED_ERROR = 0.062813

@dataclass(frozen=True)
class GStabParams:
    """Parameters of G-stab; their meaning and source are in the module docstring."""

    alpha_z: float = param(10.0, gt=0.0, le=1000.0, unit="1/s")
    beta_z: float = param(2.5, gt=0.0, le=1000.0, unit="1/s")
    tau: float = param(1.0, gt=0.0, le=100.0, unit="s")
    c: float = param(0.5, ge=0.0, le=10.0, unit="m/N")
    k: float = param(200.0, gt=0.0, le=100000.0, unit="N/m")
    c2: float = param(1.0, ge=0.0, le=1000.0, unit="s")
    dt: float = param(0.005, gt=0.0, le=0.1, unit="s")
    samples: int = param(500, ge=1, le=MAX_LIFTED_SAMPLES, unit="samples")
    q: float = param(0.99, ge=0.0, le=1.0, unit="1")
    l: float = param(1.0, ge=0.0, le=100.0, unit="1")
    goal_gap: float = param(5.0, ge=-100.0, le=100.0, unit="m")
    f_d: float = param(0.0, ge=-1000.0, le=1000.0, unit="N")
    form: str = "derived"
    epochs: int = param(400, ge=1, le=100000, unit="epochs")
    l_sweep_max: float = param(4.0, gt=0.0, le=100.0, unit="1")
    locus_alpha_z: float = param(48.0, gt=0.0, le=1000.0, unit="1/s")
    locus_beta_z: float = param(12.0, gt=0.0, le=1000.0, unit="1/s")
    locus_tau: float = param(1.0, gt=0.0, le=100.0, unit="s")
    locus_c2: float = param(1.0, ge=0.0, le=1000.0, unit="s")
    locus_ck_max: float = param(10000.0, gt=0.0, le=10000000.0, unit="1")
    locus_points: int = param(401, ge=2, le=100000, unit="points")
    random_systems: int = param(2000, ge=1, le=1000000, unit="systems")
    search: bool = True

# The grid of natural values searched for the unstated parameters (beta_z = alpha_z / 4).
def dt_for_reported_range(params: GStabParams) -> float | None:
    """The control period (s) at which the stable range ends at exactly 2.09, other params kept."""
    def gap(dt: float) -> float:
        system = discretize_zoh(_continuous(params), dt)
        return ilc_stable_l_range(params.q, system.cb1)[1] - REPORTED_HI

    grid = np.geomspace(1e-5, 1.0, 61)
    values = np.array([gap(dt) for dt in grid])
    crossings = np.flatnonzero(np.sign(values[:-1]) != np.sign(values[1:]))
    if crossings.size == 0:
        return None
    i = int(crossings[0])
    return float(brentq(gap, grid[i], grid[i + 1], xtol=1e-12))


def _continuous(params: GStabParams, **changes: Any) -> Any:
    p = replace(params, **changes)
    return coupled_state_space(p.alpha_z, p.beta_z, p.tau, p.c, p.k, p.c2, form=p.form)


def _random_positive_systems(ctx: RunContext, count: int) -> tuple[int, float]:
    """How many of ``count`` log-uniform random positive parameter sets are stable, and the
    largest real part of an eigenvalue relative to its modulus among them."""
    draws = np.exp(ctx.rng.uniform(np.log(1e-3), np.log(1e3), size=(count, 6)))
    stable, worst = 0, -np.inf
    for row in draws:
        result = coupled_stability(*row)
        stable += int(result.stable)
        worst = max(worst, float(np.max(result.eigenvalues.real / np.abs(result.eigenvalues))))
    return stable, worst


def _root_loci(params: GStabParams) -> dict[str, Any]:
    gains = np.linspace(0.0, params.locus_ck_max, int(params.locus_points))
    args = (params.locus_alpha_z, params.locus_beta_z, params.locus_tau,
            params.locus_c2, gains)
    both = coupling_root_locus(*args, level="both")
    accel = coupling_root_locus(*args, level="acceleration")
    return {"both": both, "accel": accel}


def _ilc_agreement(params: GStabParams, analysis: Any,
                   phi: float) -> tuple[bool, bool, np.ndarray]:
    """Run the epochs sample by sample on (38)-(39) and compare with the lifted system.

    Returns whether every epoch equals the lifted recursion (40)-(41), whether the epochs
    converge towards e_inf of (43) when rho < 1 (diverge when rho >= 1) by a factor >= 10,
    and the max |e| per epoch.
    """
    system = discretize_zoh(_continuous(params), params.dt)
    samples, q, l, f_d = params.samples, params.q, params.l, params.f_d
    run = simulate_ilc(system, samples, q, l, params.epochs, f_d=f_d, phi=phi)
    P = lifted_plant(system, samples)
    r = exogenous_response(system, samples, f_d=f_d, phi=phi)
    learned, same = np.zeros(samples + 1), True
    with np.errstate(over="ignore", invalid="ignore"):
        for errors in run.errors:
            lifted = f_d - (P @ learned + r)
            scale = np.max(np.abs(lifted))
            if not np.isfinite(scale) or scale > 1e100:
                break
            same &= bool(np.max(np.abs(errors - lifted)) <= 1e-8 * max(scale, 1.0))
            learned = q * (learned + l * lifted)
    per_epoch = run.max_abs_error
    if analysis.stable:
        distance = np.max(np.abs(run.errors - analysis.asymptotic_error), axis=1)
        trend = bool(distance[-1] <= 0.1 * distance[0])
    else:
        trend = bool(not np.isfinite(per_epoch[-1]) or per_epoch[-1] >= 10.0 * per_epoch[0])
    return same, trend, per_epoch


def _spectral_sweep(params: GStabParams) -> tuple[np.ndarray, np.ndarray]:
    system = discretize_zoh(_continuous(params), params.dt)
    P = lifted_plant(system, min(int(params.samples), 200))
    gains = np.linspace(0.0, params.l_sweep_max, 81)
    radii = np.array([spectral_radius(learning_matrix(P, params.q, g)) for g in gains])
    return gains, radii


def _other_readings(params: GStabParams) -> dict[str, Any]:
    """Two other readings of (40)-(42), measured at the params (T capped at 200 for speed).

    Without the shift (P of (40) as printed, zero diagonal) the spectral radius is Q for any L.
    Asking for monotone convergence (||Q(I - L P)||_2 < 1, convex in L) gives an interval of L
    whose upper end is found by bisection.
    """
    system = discretize_zoh(_continuous(params), params.dt)
    P = lifted_plant(system, min(int(params.samples), 200))
    unshifted = np.zeros_like(P)
    unshifted[1:] = P[:-1]
    big_gain = 10.0 * params.l_sweep_max
    rho_unshifted = spectral_radius(learning_matrix(unshifted, params.q, big_gain))

    def contracts(gain: float) -> bool:
        return bool(np.linalg.norm(learning_matrix(P, params.q, gain), 2) < 1.0)

    end = None
    if contracts(0.0):
        low, high = 0.0, 1.0
        while contracts(high) and high < 1e6:
            low, high = high, 2.0 * high
        for _ in range(40):
            middle = 0.5 * (low + high)
            low, high = (middle, high) if contracts(middle) else (low, middle)
        end = low
    return {"unshifted_spectral_radius_at_large_l": rho_unshifted, "large_l": big_gain,
            "monotone_l_range_end": end}


@register(
    "G-stab",
    title="Stability of coupled DMPs and of the coupling-term ILC (root locus, lifted ILC)",
    source="G5 (eqs 30-43), Fig. 4",
    params=GStabParams(),
    quick=replace(GStabParams(), search=False, random_systems=300, locus_points=101, epochs=200),
    reported={"coupled_dmps": "stable for all positive parameters",
              "fig4": "acceleration-only: imaginary parts grow with ck; velocity+acceleration: "
                      "near the real axis",
              "stable_l_range": [0.0, REPORTED_HI], "max_error_norm_N": REPORTED_ERROR},
)
def run(params: GStabParams, ctx: RunContext) -> ExperimentResult:
    phi = params.alpha_z * params.beta_z * params.goal_gap
    n_random = int(params.random_systems)
    stable_count, worst_ratio = _random_positive_systems(ctx, n_random)
    ctx.progress(1, 5, "random systems")
    loci = _root_loci(params)
    accel_imag = np.max(np.abs(loci["accel"].poles.imag), axis=1)
    both_imag = np.max(np.abs(loci["both"].poles.imag), axis=1)
    ctx.progress(2, 5, "root loci")
    analysis = analyse_ilc(params.alpha_z, params.beta_z, params.tau, params.c,
                           params.k, params.c2, params.q, params.l, params.dt,
                           params.samples, f_d=params.f_d, phi=phi, form=params.form)
    same, trend, per_epoch = _ilc_agreement(params, analysis, phi)
    gains, radii = _spectral_sweep(params)
    ctx.progress(3, 5, "lifted ILC")
    dt_star = dt_for_reported_range(params)
    readings = _other_readings(params)
    search = (search_unstated(params.q, params.l, params.samples, params.goal_gap,
                              params.f_d, reported_hi=REPORTED_HI,
                              reported_error=REPORTED_ERROR) if params.search else None)
    ctx.progress(4, 5, "search")
    max_error = float(np.max(np.abs(analysis.asymptotic_error)))
    lo, hi = analysis.l_range
    measured = {
        "random_positive_systems": n_random, "random_systems_stable": stable_count,
        "random_systems_max_re_over_abs": worst_ratio,
        "coupled_eigenvalues": [[float(v.real), float(v.imag)] for v in
                                coupled_stability(params.alpha_z, params.beta_z,
                                                  params.tau, params.c, params.k,
                                                  params.c2, form=params.form).eigenvalues],
        "locus_accel_max_imag_at_ck_max": float(accel_imag[-1]),
        "locus_both_max_imag": float(np.max(both_imag)),
        "locus_all_poles_stable": bool(np.all(loci["accel"].poles.real < 0)
                                       and np.all(loci["both"].poles.real < 0)),
        "cb1": analysis.cb1, "stable_l_range": [lo, hi],
        "spectral_radius_at_l": analysis.spectral_radius, "ilc_stable_at_l": analysis.stable,
        "max_error_norm_N": max_error,
        "steady_state_error_N": abs(steady_state_error(params, phi)),
        "l2_error_norm_N": float(np.linalg.norm(analysis.asymptotic_error)),
        "epochs_equal_lifted_recursion": same,
        "epochs_converge_as_predicted": trend,
        "dt_giving_reported_range_s": dt_star,
        **readings,
    }
    if dt_star is not None:
        at_star = analyse_ilc(params.alpha_z, params.beta_z, params.tau, params.c,
                              params.k, params.c2, params.q, params.l, dt_star,
                              params.samples, f_d=params.f_d, phi=phi, form=params.form)
        measured["max_error_norm_at_that_dt_N"] = float(np.max(np.abs(at_star.asymptotic_error)))
    if search is not None:
        measured["search"] = _search_summary(search)
    checks = _checks(measured, accel_imag)
    ctx.progress(5, 5)
    return ExperimentResult(measured, checks,
                            _figures(loci, gains, radii, analysis, per_epoch, params),
                            notes=_notes(params, measured, search))


def _search_summary(search: SearchOutcome) -> dict[str, Any]:
    return {
        "grid": {name: list(values) for name, values in SEARCH_GRID.items()},
        "forms": list(SEARCH_FORMS), "error_norms": list(ERROR_NORMS),
        "phi_readings": list(PHI_READINGS),
        "combinations": search.combinations,
        "range_matches": len(search.range_matches),
        "both_match": search.both_match[:20],
        "best_error_among_range_matches": search.best,
    }


def _checks(measured: dict[str, Any], accel_imag: np.ndarray) -> list[Check]:
    n = measured["random_positive_systems"]
    grows = bool(np.all(np.diff(accel_imag[1:]) > 0))
    near_real = bool(measured["locus_both_max_imag"] <= 0.1 * accel_imag[-1])
    return [
        Check.true(f"coupled DMPs stable for {n} random positive parameter sets (1e-3..1e3)",
                   measured["random_systems_stable"] == n,
                   reported="stable for all positive parameters"),
        Check.true("Fig. 4: both-level and acceleration-only poles stay in the left half plane",
                   measured["locus_all_poles_stable"], reported="both schemes remain stable"),
        Check.true("Fig. 4: acceleration-only imaginary part grows with ck, both-level stays "
                   "within 10 % of it", grows and near_real,
                   reported="imaginary part grows only for acceleration-only coupling",
                   criterion="accel |Im| strictly increasing in ck > 0 and both-level max |Im| "
                             "<= 0.1 x accel |Im| at ck_max"),
        Check.true("sample-by-sample ILC epochs equal the lifted recursion (40)-(41)",
                   measured["epochs_equal_lifted_recursion"], reported="lifted form (40)",
                   criterion="every epoch's error within 1e-8 (relative) of the lifted one"),
        Check.true("sample-by-sample ILC epochs converge to e_inf iff rho < 1",
                   measured["epochs_converge_as_predicted"],
                   reported="asymptotically stable iff rho(Q(I - L P)) < 1 (42)",
                   criterion="rho < 1: distance to e_inf (43) shrinks >= 10x over the epochs; "
                             "rho >= 1: max |e| grows >= 10x"),
        Check.close("upper end of the stable L range", measured["stable_l_range"][1],
                    REPORTED_HI, atol=HI_TOLERANCE),
        # Not an independent confirmation: the steady state of (43) depends on beta_z, c and k
        # only, and beta_z = 2.5 is the value the search found to give this number with the
        # paper's c and k. The check says that choice is consistent; the range check does not.
        Check.close("maximal asymptotic error norm with L = 1 (N) at the beta_z the search "
                    "pinned to it (a consistency check of that choice)",
                    measured["max_error_norm_N"], REPORTED_ERROR, rtol=ERROR_RTOL),
    ]


# The notes, in one place; _notes fills them in.
NOTES = {
    "range": "At the chosen params C B1 = {cb1:.6g}, so the stable range is [{lo:.4g}, {hi:.4g})"
             " (paper: [0, {reported_hi:g}]) and the maximal asymptotic error is"
             " {max_error_norm_N:.6g} N (paper: {reported_error:g} N).",
    "shift": "With the one-sample shift Q(I - LP) is triangular, so its spectral radius is"
             " |Q(1 - L C B1)| for every T: 'T <= 500' cannot change the range; {reported_hi:g}"
             " pins C B1 to {pinned_cb1:.4f}.",
    "readings": "Other readings: without the shift (P of (40) as printed) rho ="
                " {unshifted_spectral_radius_at_large_l:.4g} even at L = {large_l:g}, an"
                " unbounded range; monotone convergence (||Q(I - LP)||_2 < 1) holds up to L ="
                " {monotone_end}; {monotone_verdict}.",
    "dt": "Keeping the other params, the range ends at {reported_hi:g} only for dt ="
          " {dt_giving_reported_range_s:.6g} s, not a natural control period; there the error"
          " norm is {max_error_norm_at_that_dt_N:.6g} N.",
    "no_dt": "No control period makes the range end at {reported_hi:g} with the other params"
             " kept.",
    "search": "Search: {combinations} combinations (forms x alpha_z with beta_z = alpha_z/4 x"
              " tau x c2 x dt x c with ck = 100); {range_matches} give a range end within"
              " {hi_tolerance} of {reported_hi:g}; {both_match} of those also give an error"
              " norm within {error_rtol:.0e} (relative) of {reported_error:g} N under one of"
              " {readings} readings (norm x Phi).",
    "best": "Closest among the range matches: {settings}.",
    "joint": "Joint match: form {form}, alpha_z = {alpha_z:g}, tau = {tau:g} s, c2 = {c2:g},"
             " dt = {dt:g} s, c = {c:g}, k = {k:g}: range end {hi:.4f}, {norm} error"
             " {error:.6g} N (its steady state {steady:.6g} N).",
    "no_paper_c": "No joint match has the paper's c = 0.5 (with ck = 100, k = 200); the matches"
                  " above need another c and are not counted as a reproduction.",
    "steady": "The steady state of (43) (DC gains of the continuous system) is"
              " {steady_state_error_N:.6g} N; in the derived form it is (1-Q) k beta_z gap /"
              " ((1-Q)(beta_z + 2ck) + 2 Q L k) for F_d = 0, independent of alpha_z, tau, c2"
              " and dt, and the maximal error equals it when T dt is long compared with the"
              " plant's slow time constant.",
}
BEST_KEYS = ("form", "alpha_z", "beta_z", "tau", "c2", "dt", "c", "k", "norm", "error")


def _notes(params: GStabParams, measured: dict[str, Any],
           search: SearchOutcome | None) -> str:
    lo, hi = measured["stable_l_range"]
    end = measured["monotone_l_range_end"]
    values = {**measured, "lo": lo, "hi": hi, "reported_hi": REPORTED_HI,
              "reported_error": REPORTED_ERROR, "pinned_cb1": (1 + 1 / params.q) / REPORTED_HI,
              "monotone_end": "none" if end is None else format(end, ".4g"),
              "monotone_verdict": (f"neither gives {REPORTED_HI:g}"
                                   if end is None or abs(end - REPORTED_HI) > HI_TOLERANCE
                                   else f"the monotone reading gives {REPORTED_HI:g}")}
    keys = ["range", "shift", "readings",
            "no_dt" if measured["dt_giving_reported_range_s"] is None else "dt"]
    parts = [NOTES[key].format(**values) for key in keys]
    if search is not None:
        parts += _search_notes(params, search, values)
    parts.append(NOTES["steady"].format(**values))
    return " ".join(parts)


def _search_notes(params: GStabParams, search: SearchOutcome,
                  values: dict[str, Any]) -> list[str]:
    parts = [NOTES["search"].format(
        **values, combinations=search.combinations, range_matches=len(search.range_matches),
        both_match=len(search.both_match), hi_tolerance=HI_TOLERANCE, error_rtol=ERROR_RTOL,
        readings=len(ERROR_NORMS) * len(PHI_READINGS))]
    if search.best is not None:
        best = search.best
        parts.append(NOTES["best"].format(settings=", ".join(
            f"{key}={best[key]:.6g}" if isinstance(best[key], float) else f"{key}={best[key]}"
            for key in BEST_KEYS)))
    for match in search.both_match:
        scale = 1.0 if match["norm"].endswith("|gap") else match["alpha_z"] * match["beta_z"]
        steady = abs(steady_state_error(_matched(params, match), scale * params.goal_gap))
        parts.append(NOTES["joint"].format(**match, steady=steady))
    if search.both_match and all(m["c"] != 0.5 for m in search.both_match):
        parts.append(NOTES["no_paper_c"])
    return parts


def _matched(params: GStabParams, match: dict[str, Any]) -> GStabParams:
    """``params`` with the values of a search match (which also holds non-param scores)."""
    names = set(params_as_dict(params))
    return replace(params, **{key: value for key, value in match.items() if key in names})


def steady_state_error(params: GStabParams, phi: float) -> float:
    """Limit of e_inf(j) for large j from the continuous DC gains ``-C A^-1 B`` (N)."""
    return ilc_steady_state_error(_continuous(params), params.q, params.l, params.f_d, phi)


def _figures(loci: dict[str, Any], gains: np.ndarray, radii: np.ndarray, analysis: Any,
             per_epoch: np.ndarray, params: GStabParams) -> dict[str, Any]:
    return {"root_locus": _locus_figure(loci, params),
            "ilc_spectral_radius": _radius_figure(gains, radii, analysis, params),
            "ilc_asymptotic_error": _error_figure(analysis, per_epoch, params)}


def _locus_figure(loci: dict[str, Any], params: GStabParams) -> Any:
    fig, axes = new_figure(1, 2, width=8.0, height_per_row=3.4)
    titles = {"both": "velocity & acceleration", "accel": "acceleration only"}
    for ax, key in zip(axes[0], ("both", "accel"), strict=True):
        poles = loci[key].poles
        for branch, colour in ((0, "tab:red"), (1, "tab:green")):
            ax.plot(poles[:, branch].real, poles[:, branch].imag, ".", ms=2, color=colour)
            ax.plot(poles[0, branch].real, poles[0, branch].imag, "o", color=colour)
            ax.plot(poles[-1, branch].real, poles[-1, branch].imag, "o", mfc="none",
                    color=colour)
        ax.axvline(0.0, color="0.6", lw=0.8)
        ax.set_title(f"{titles[key]}, ck = 0..{params.locus_ck_max:g}, c2 = "
                     f"{params.locus_c2:g}", fontsize=9)
        ax.set_xlabel("Re (1/s)")
        ax.set_ylabel("Im (1/s)")
    return fig


def _radius_figure(gains: np.ndarray, radii: np.ndarray, analysis: Any,
                   params: GStabParams) -> Any:
    fig, axes = new_figure(1, 1)
    ax = axes[0, 0]
    ax.plot(gains, radii, label="rho(Q(I - L P))")
    ax.axhline(1.0, color="0.5", ls=":")
    ax.axvline(analysis.l_range[1], color="tab:green", ls="--",
               label=f"end of stable range {analysis.l_range[1]:.3g}")
    ax.axvline(REPORTED_HI, color="tab:red", ls=":", label=f"paper: {REPORTED_HI:g}")
    ax.set_xlabel("learning gain L")
    ax.set_ylabel("spectral radius")
    ax.set_title(f"Lifted ILC, Q = {params.q:g}, dt = {params.dt:g} s", fontsize=9)
    ax.legend(fontsize=8)
    return fig


def _error_figure(analysis: Any, per_epoch: np.ndarray, params: GStabParams) -> Any:
    fig, axes = new_figure(2, 1)
    t = (np.arange(analysis.asymptotic_error.size) + 1) * params.dt
    axes[0, 0].plot(t, analysis.asymptotic_error)
    axes[0, 0].axhline(-REPORTED_ERROR, color="tab:red", ls=":",
                       label=f"paper: {REPORTED_ERROR:g} N")
    axes[0, 0].axhline(REPORTED_ERROR, color="tab:red", ls=":")
    axes[0, 0].set_xlabel("t (s)")
    axes[0, 0].set_ylabel("e_inf (N)")
    axes[0, 0].legend(fontsize=8)
    axes[0, 0].set_title(f"Asymptotic error (43), L = {params.l:g}", fontsize=9)
    finite = np.where(np.isfinite(per_epoch), per_epoch, np.nan)
    axes[1, 0].semilogy(np.arange(finite.size), finite)
    axes[1, 0].set_xlabel("epoch")
    axes[1, 0].set_ylabel("max |e| (N)")
    return fig

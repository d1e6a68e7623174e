"""S-table2: the preposition table (Table II) counted from an arcs corpus (S3).

The real corpus (Google Books syntactic n-grams, arcs) is public but large and not available
offline, so this experiment writes a synthetic corpus in the real arcs format (gzip, several
files, mixed letter case, ``refrigerator`` for ``fridge``, decoys and malformed lines) and
counts it. Its ground truth is stated: objects and locations are planted with Table I's
P_L(location | object) as weights, and prepositions with Table II's shares as weights (the
rest of each location's share goes to "near"). The measured table is therefore that of the
synthetic corpus; the checks verify that the counter recovers the corpus' planted counts
exactly (not the paper's numbers, which a synthetic corpus cannot test).
"""

from __future__ import annotations

import csv
import io
import tempfile
from dataclasses import dataclass, replace
from importlib import resources
from pathlib import Path

from ..spatial import CommonSense, count_corpus, write_synthetic_arcs
from . import Check, ExperimentResult, RunContext, register
from ._params import param


@dataclass(frozen=True)
class STable2Params:
    """Parameters of S-table2; their meaning and source are in the module docstring."""

    n_lines: int = param(300000, ge=1, le=100000000, unit="lines")
    n_pool: int = param(6000, ge=1, le=10000000, unit="lines")
    n_files: int = param(3, ge=1, le=1000, unit="files")
    n_workers: int = param(1, ge=1, le=256, unit="processes")


def table_ii() -> dict[str, list[tuple[str, float]]]:
    """The paper's Table II: location -> [(preposition, percent), ...] (reported)."""
    text = resources.files("comotion.spatial").joinpath("data/table2_prepositions.tsv").read_text()
    rows = [r for r in csv.reader(io.StringIO(text), delimiter="\t")
            if r and not r[0].startswith("#")][1:]
    return {r[0]: [(r[i], float(r[i + 1])) for i in (1, 3) if len(r) > i + 1 and r[i]]
            for r in rows}


def planted_prepositions() -> dict[str, dict[str, float]]:
    """Generating weights of the synthetic corpus: Table II shares, the rest as 'near'."""
    weights = {}
    for loc, entries in table_ii().items():
        row = {prep: pct / 100 for prep, pct in entries}
        rest = 1.0 - sum(row.values())
        if rest > 1e-9:
            row["near"] = rest
        weights[loc] = row
    return weights


def _top_two(row: dict[str, int]) -> list[tuple[str, float]]:
    total = sum(row.values())
    ranked = sorted(row.items(), key=lambda kv: (-kv[1], kv[0]))[:2]
    return [(prep, round(100 * n / total, 1)) for prep, n in ranked] if total else []


@register(
    "S-table2",
    title="Preposition table counted from a synthetic arcs corpus with planted frequencies",
    source="S3, Table II",
    params=STable2Params(),
    quick=replace(STable2Params(), n_lines=30000, n_pool=3000),
    reported={loc: [f"{p} {pct:g}%" for p, pct in entries] for loc, entries in table_ii().items()},
)
def run(params: STable2Params, ctx: RunContext) -> ExperimentResult:
    common = CommonSense.table_i()
    pair_weights = {o: common.distribution(o) for o in common.objects}
    with tempfile.TemporaryDirectory(prefix="s-table2-") as folder:
        paths = [Path(folder) / f"arcs-{i:02d}.gz" for i in range(params.n_files)]
        corpus = write_synthetic_arcs(paths, ctx.rng, pair_weights, planted_prepositions(),
                                      n_lines=params.n_lines, n_pool=params.n_pool)
        counts = count_corpus(corpus.paths, common.objects, common.locations,
                              n_workers=params.n_workers, scheduler=ctx.scheduler)
    measured_table = {loc: _top_two(row) for loc, row in counts.prepositions.items()}
    planted_table = {loc: _top_two(row) for loc, row in corpus.prepositions.items()}
    measured = {
        "table_synthetic_corpus": {loc: [f"{p} {pct:g}%" for p, pct in row]
                                   for loc, row in measured_table.items()},
        "lines": counts.lines,
        "malformed": counts.malformed,
        "planted_lines": corpus.lines,
        "planted_malformed": corpus.malformed,
        "pattern_matches_total": sum(sum(r.values()) for r in counts.counts.values()),
    }
    top_agrees = all(measured_table[loc][:1] == planted_table[loc][:1] for loc in planted_table
                     if planted_table[loc])
    checks = [
        Check.true("N_obj,loc equals the corpus' planted counts for every pair",
                   counts.counts == corpus.counts, reported="planted counts (synthetic corpus)"),
        Check.true("N_obj equals the planted object-preposition counts",
                   counts.n_obj == corpus.n_obj, reported="planted counts (synthetic corpus)"),
        Check.true("preposition counts equal the planted ones for every location",
                   counts.prepositions == corpus.prepositions,
                   reported="planted counts (synthetic corpus)"),
        Check.true("lines and malformed lines equal the planted numbers",
                   (counts.lines, counts.malformed) == (corpus.lines, corpus.malformed),
                   reported=[corpus.lines, corpus.malformed]),
        Check.true("most frequent preposition per location as planted", top_agrees,
                   reported="planted top preposition (synthetic corpus)"),
    ]
    return ExperimentResult(measured, checks, notes=(
        "Counted from a synthetic corpus (the real Google Books arcs corpus is not available"
        " offline). Its prepositions were planted with Table II's shares as weights, so the"
        " measured table resembles Table II by construction and says nothing about the real"
        " corpus; the checks test that the counter recovers the planted counts exactly."
    ))

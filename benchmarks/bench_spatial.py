"""Spatial benchmarks: mixture reduction at the scale of a memory, and arcs corpus counting.

Peers, measured in the same run (each time the fastest of several runs; the notes give the
load average of the machine, which is shared):
- Runnalls 1000 -> 10 in 3-D: a cached numpy version of the same algorithm (full cost matrix,
  log det of every component kept, the merged row recomputed vectorised, row minima kept and
  the rows whose minimum pointed at the merged pair rescanned vectorised) against comotion's
  numba kernel; and a naive version that recomputes every pair's bound at every step.
- West 1000 -> 10 in 3-D: a cached numpy version (inverse and log det of every component
  kept, KL distances of the least-weight component vectorised) against the numba kernel.
- Williams 100 -> 10 in 3-D: a numpy version of the same algorithm (the same cached terms,
  vectorised over pairs) against the numba kernel; then the kernel alone at 1000 -> 10 in
  the full run (200 -> 10 in the quick one). Its cost is O(n^3) overlap integrals on a
  dense mixture: every candidate's ISE changes at every merge.
- The Tracker Component Library's Python port (PyPI ``nrl-tracker``, ``pytcl.clustering``):
  its Runnalls (all pairs recomputed at every step, in Python) at 60 -> 10 and its West
  (``WestGaussReduction``) at 300 -> 10, each beside comotion's at the same size, with a
  check that both give the same reduced mixture. It has no Williams.
- Support surfaces: Runnalls 1000 -> 10 with a constraint that makes every pair neighbours
  (its overhead alone) and all three rules on a kitchen-like mixture (72 sightings on a table
  and three fridge shelves, deviation bound 0.4 m) with the kitchen's surfaces, each beside
  the same reduction without them.
- 10 -> 5 in 4-D, the reduction the memory runs after every episode: all three rules, per
  call including validation of the result.
- Counting: ``zcat FILE | wc -l`` and a plain Python ``gzip.open`` + split loop over the same
  generated file; scaling of comotion's counter from 1 to 2 worker processes.
"""

from __future__ import annotations

import gzip
import os
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from _timing import median_seconds, row
from comotion.spatial import (
    CommonSense,
    GaussianMixture,
    SupportSurfaces,
    count_corpus,
    reduce,
    write_synthetic_arcs,
)
from comotion.spatial._reduction import _merge_pair  # the library's (numba) pair merge


def random_mixture(n: int, seed: int = 0) -> GaussianMixture:
    rng = np.random.default_rng(seed)
    A = rng.normal(0, 0.1, (n, 3, 3))
    return GaussianMixture(rng.uniform(0.5, 2.0, n), rng.normal(0, 1, (n, 3)),
                           A @ A.transpose(0, 2, 1) + 0.01 * np.eye(3))


def _pair_bounds(w, mu, cov, logdet, rows, cols):  # type: ignore[no-untyped-def]
    total = w[rows] + w[cols]
    a, b = w[rows] / total, w[cols] / total
    diff = mu[rows] - mu[cols]
    merged = (a[:, None, None] * cov[rows] + b[:, None, None] * cov[cols]
              + (a * b)[:, None, None] * diff[:, :, None] * diff[:, None, :])
    return 0.5 * (total * np.linalg.slogdet(merged)[1] - w[rows] * logdet[rows]
                  - w[cols] * logdet[cols])


def _merge_in_place(w, mu, cov, i, j):  # type: ignore[no-untyped-def]
    w[i] = _merge_pair(w, mu, cov, i, j, mu[i], cov[i])


def cached_numpy_west(g: GaussianMixture, target: int) -> tuple[tuple[int, ...], ...]:
    """West: least weight into its KL-nearest, with each component's inverse and log det kept."""
    w, mu, cov = g.weights.copy(), g.means.copy(), g.covariances.copy()
    d = mu.shape[1]
    inverse, logdet = np.linalg.inv(cov), np.linalg.slogdet(cov)[1]
    owner = np.arange(len(w))
    alive = np.ones(len(w), dtype=bool)
    while alive.sum() > target:
        live = np.flatnonzero(alive)
        i = int(live[np.argmin(w[live])])
        others = live[live != i]
        diff = mu[others] - mu[i]
        kl = 0.5 * (np.einsum("kab,ba->k", inverse[others], cov[i])
                    + np.einsum("ka,kab,kb->k", diff, inverse[others], diff) - d
                    + logdet[others] - logdet[i])
        j = int(others[np.argmin(kl)])
        _merge_in_place(w, mu, cov, i, j)
        inverse[i], logdet[i] = np.linalg.inv(cov[i]), np.linalg.slogdet(cov[i])[1]
        alive[j] = False
        owner[owner == j] = i
    return _clusters(owner, alive)


def memory_mixture(seed: int = 0) -> GaussianMixture:
    """10 components in 4-D, the size the memory reduces after every episode."""
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(10, 4, 4))
    return GaussianMixture(rng.uniform(0.1, 1.0, 10), rng.normal(size=(10, 4)),
                           A @ A.transpose(0, 2, 1) / 4 + 0.1 * np.eye(4))


def _clusters(owner: np.ndarray, alive: np.ndarray) -> tuple[tuple[int, ...], ...]:
    return tuple(tuple(np.flatnonzero(owner == s).tolist()) for s in np.flatnonzero(alive))


def naive_runnalls(g: GaussianMixture, target: int) -> int:
    """Recompute all pair bounds at every step."""
    w, mu, cov = g.weights.copy(), g.means.copy(), g.covariances.copy()
    while len(w) > target:
        rows, cols = np.triu_indices(len(w), 1)
        logdet = np.linalg.slogdet(cov)[1]
        k = int(np.argmin(_pair_bounds(w, mu, cov, logdet, rows, cols)))
        i, j = int(rows[k]), int(cols[k])
        _merge_in_place(w, mu, cov, i, j)
        w, mu, cov = (np.delete(x, j, axis=0) for x in (w, mu, cov))
    return len(w)


def cached_numpy_runnalls(g: GaussianMixture, target: int) -> tuple[tuple[int, ...], ...]:
    """The numba kernel's algorithm in numpy: cost matrix, cached log dets, row minima."""
    w, mu, cov = g.weights.copy(), g.means.copy(), g.covariances.copy()
    n = len(w)
    logdet = np.linalg.slogdet(cov)[1]
    cost = np.full((n, n), np.inf)
    rows, cols = np.triu_indices(n, 1)
    cost[rows, cols] = _pair_bounds(w, mu, cov, logdet, rows, cols)
    cost[cols, rows] = cost[rows, cols]
    row_min, row_arg = cost.min(axis=1), cost.argmin(axis=1)
    alive = np.ones(n, dtype=bool)
    owner = np.arange(n)
    for _ in range(n - target):
        i = int(np.argmin(row_min))
        i, j = sorted((i, int(row_arg[i])))
        _merge_in_place(w, mu, cov, i, j)
        logdet[i] = np.linalg.slogdet(cov[i])[1]
        alive[j] = False
        owner[owner == j] = i
        cost[j, :] = cost[:, j] = np.inf
        row_min[j] = np.inf
        live = np.flatnonzero(alive)
        live = live[live != i]
        values = _pair_bounds(w, mu, cov, logdet, np.full(len(live), i), live)
        cost[i, live] = cost[live, i] = values
        row_min[i], row_arg[i] = cost[i].min(), cost[i].argmin()
        pointed = (row_arg[live] == i) | (row_arg[live] == j)
        smaller = values < row_min[live]
        row_min[live[smaller]], row_arg[live[smaller]] = values[smaller], i
        rescan = live[pointed & ~smaller]
        if len(rescan):
            row_min[rescan], row_arg[rescan] = cost[rescan].min(axis=1), cost[rescan].argmin(axis=1)
    return _clusters(owner, alive)


def _merge_many(w, mu, cov, a, b):  # type: ignore[no-untyped-def]
    """Moment-preserving merges of the slot pairs (a[k], b[k]), vectorised."""
    total = w[a] + w[b]
    x, y = w[a] / total, w[b] / total
    diff = mu[a] - mu[b]
    return (total, x[:, None] * mu[a] + y[:, None] * mu[b],
            x[:, None, None] * cov[a] + y[:, None, None] * cov[b]
            + (x * y)[:, None, None] * diff[:, :, None] * diff[:, None, :])


def _overlap_many(wa, ma, sa, wb, mb, sb):  # type: ignore[no-untyped-def]
    """wa wb N(ma; mb, sa + sb), broadcasting over leading axes."""
    s = sa + sb
    diff = ma - mb
    quad = np.sum(diff * np.linalg.solve(s, diff[..., None])[..., 0], axis=-1)
    return wa * wb * np.exp(-0.5 * (quad + np.linalg.slogdet(s)[1]
                                    + ma.shape[-1] * np.log(2 * np.pi)))


def numpy_williams(g: GaussianMixture, target: int) -> tuple[tuple[int, ...], ...]:
    """The numba kernel's algorithm in numpy: the same cached terms, vectorised over pairs."""
    w, mu, cov = g.weights.copy(), g.means.copy(), g.covariances.copy()
    w0, mu0, cov0 = g.weights, g.means, g.covariances
    n = len(w)
    alive, size, owner = np.ones(n, dtype=bool), np.ones(n, dtype=int), np.arange(n)
    gram = _overlap_many(w[:, None], mu[:, None], cov[:, None], w[None], mu[None], cov[None])
    residual, cross, change2 = np.zeros(n), np.zeros((n, n)), np.zeros((n, n))
    merged_originals: list[int] = []

    def new_pairs(a, b):  # type: ignore[no-untyped-def]
        mw, mm, mc = _merge_many(w, mu, cov, a, b)
        own = (_overlap_many(mw, mm, mc, w[a], mu[a], cov[a])
               + _overlap_many(mw, mm, mc, w[b], mu[b], cov[b]))
        change2[a, b] = (_overlap_many(mw, mm, mc, mw, mm, mc) - 2 * own + gram[a, a]
                         + gram[b, b] + 2 * gram[a, b])
        clusters = np.flatnonzero(alive & (size > 1))
        originals = np.array(merged_originals, dtype=int)
        cross[a, b] = (np.sum(_overlap_many(mw[:, None], mm[:, None], mc[:, None], w[clusters],
                                            mu[clusters], cov[clusters]), axis=1)
                       - np.sum(_overlap_many(mw[:, None], mm[:, None], mc[:, None],
                                              w0[originals], mu0[originals], cov0[originals]),
                                axis=1))

    new_pairs(*np.triu_indices(n, 1))
    while alive.sum() > target:
        live = np.flatnonzero(alive)
        a, b = (live[x] for x in np.triu_indices(len(live), 1))
        k = int(np.argmin(change2[a, b] + 2 * (cross[a, b] - residual[a] - residual[b])))
        i, j = int(a[k]), int(b[k])
        nw, nm, nc = (x[0] for x in _merge_many(w, mu, cov, np.array([i]), np.array([j])))
        others = live[(live != i) & (live != j)]
        pa, pb = (others[x] for x in np.triu_indices(len(others), 1))
        mw, mm, mc = _merge_many(w, mu, cov, pa, pb)
        cross[pa, pb] += (_overlap_many(mw, mm, mc, nw, nm, nc)
                          - _overlap_many(mw, mm, mc, w[i], mu[i], cov[i])
                          - _overlap_many(mw, mm, mc, w[j], mu[j], cov[j]))
        new_row = _overlap_many(w[others], mu[others], cov[others], nw, nm, nc)
        residual[others] += new_row - gram[others, i] - gram[others, j]
        merged_originals += [x for x in (i, j) if size[x] == 1]
        w[i], mu[i], cov[i] = nw, nm, nc
        alive[j], size[i] = False, size[i] + size[j]
        owner[owner == j] = i
        gram[others, i] = gram[i, others] = new_row
        gram[i, i] = _overlap_many(nw, nm, nc, nw, nm, nc)
        clusters = np.flatnonzero(alive & (size > 1))
        originals = np.array(merged_originals, dtype=int)
        residual[i] = (np.sum(gram[i, clusters])
                       - np.sum(_overlap_many(nw, nm, nc, w0[originals], mu0[originals],
                                              cov0[originals])))
        new_pairs(np.minimum(others, i), np.maximum(others, i))
    return _clusters(owner, alive)


def python_gzip_loop(path: Path, objects: set[bytes], locations: set[bytes]) -> int:
    """A plain gzip-and-split Python loop counting pattern (7): the simple way to do it."""
    matches = 0
    with gzip.open(path, "rb") as handle:
        for line in handle:
            fields = line.rstrip(b"\n").split(b"\t")
            if len(fields) < 3:
                continue
            tokens = [t.rsplit(b"/", 3) for t in fields[1].split(b" ")]
            for a, b, c in zip(tokens, tokens[1:], tokens[2:], strict=False):
                if (len(a) == 4 and len(b) == 4 and len(c) == 4 and a[1] == b"NN"
                        and b[2] == b"prep" and c[1] == b"NN" and a[0].lower() in objects
                        and c[0].lower() in locations):
                    matches += 1
    return matches


def _wall(func: Any) -> float:
    start = time.perf_counter()
    func()
    return time.perf_counter() - start


def _fastest(func: Any, repeat: int) -> float:
    """Wall time of the fastest of ``repeat`` runs (the machine is shared)."""
    return min(_wall(func) for _ in range(repeat))


def _cpu(func: Any, repeat: int, per: int = 1) -> str:
    """CPU time of the fastest of ``repeat`` runs (over ``per`` calls each), for the notes:
    less sensitive to the load than wall time."""
    seconds = []
    for _ in range(repeat):
        start = time.process_time()
        func()
        seconds.append(time.process_time() - start)
    return f"CPU time {min(seconds) / per * 1e3:.3g} ms"


def _load() -> str:
    return "load average {:.2f} {:.2f} {:.2f}".format(*os.getloadavg())


def bench_runnalls(quick: bool) -> list[dict[str, Any]]:
    n = 1000
    g = random_mixture(n)
    reduce(random_mixture(20), "runnalls", n_components=2)  # compile / load the kernel
    ours = _fastest(lambda: reduce(g, "runnalls", n_components=10), repeat=7)
    cpu = _cpu(lambda: reduce(g, "runnalls", n_components=10), repeat=7)
    cached = _fastest(lambda: cached_numpy_runnalls(g, 10), repeat=2 if quick else 3)
    same = set(cached_numpy_runnalls(g, 10)) == set(reduce(g, "runnalls", n_components=10).members)
    naive_n = 300 if quick else n
    small = random_mixture(naive_n)
    ours_small = _fastest(lambda: reduce(small, "runnalls", n_components=10), repeat=7)
    naive = _wall(lambda: naive_runnalls(small, 10))
    return [
        row(f"runnalls {n} -> 10 components, 3-D (numba, cached matrix + row minima)", ours,
            peer="cached numpy, same algorithm", peer_seconds=cached,
            target=">= 10x the cached numpy version and < 40 ms",
            notes=f"same clusters as the numpy version: {same}; {cpu}; {_load()}"),
        row(f"runnalls {naive_n} -> 10 components, 3-D vs naive all-pairs recompute", ours_small,
            peer="naive all-pairs (numpy)", peer_seconds=naive,
            notes=f"naive measured once; {_load()}"),
    ]


def kitchen_like_mixture(seed: int = 0) -> GaussianMixture:
    """36 sightings on a table (0.55 x 1 m at 0.75 m) and 36 on three fridge shelves, 1 cm."""
    rng = np.random.default_rng(seed)
    table = np.c_[rng.uniform(0.65, 1.2, 36), rng.uniform(-0.5, 0.5, 36), np.full(36, 0.75)]
    shelves = np.c_[rng.uniform(1.37, 1.73, 36), rng.uniform(-1.08, -0.72, 36),
                    rng.choice([0.53, 0.88, 1.23], 36)]
    means = np.concatenate([table, shelves]) + rng.normal(0.0, 0.01, (72, 3))
    return GaussianMixture(np.ones(72), means, np.tile(1e-4 * np.eye(3), (72, 1, 1)))


def bench_surfaces(quick: bool) -> list[dict[str, Any]]:
    """The support-surface constraint's cost beside the same reduction without it."""
    kitchen = SupportSurfaces(max_gap=0.4, max_step=0.06, max_stack_offset=0.15)
    everywhere = SupportSurfaces(max_gap=100.0)  # every pair neighbours: the overhead alone
    n = 1000
    g = random_mixture(n)
    reduce(random_mixture(20), "runnalls", n_components=2, surfaces=everywhere)
    free = _fastest(lambda: reduce(g, "runnalls", n_components=10), repeat=7)
    constrained = _fastest(lambda: reduce(g, "runnalls", n_components=10, surfaces=everywhere),
                           repeat=7)
    same = (reduce(g, "runnalls", n_components=10).members
            == reduce(g, "runnalls", n_components=10, surfaces=everywhere).members)
    rows = [row(f"runnalls {n} -> 10 components, 3-D, support surfaces (all neighbours)",
                constrained, peer="the same reduction without surfaces", peer_seconds=free,
                notes=f"same clusters: {same}; {_load()}")]
    kg = kitchen_like_mixture()
    for method in ("west", "runnalls", "williams"):
        def fifty(m: str = method, s: SupportSurfaces | None = kitchen) -> None:
            for _ in range(50):
                reduce(kg, m, max_deviation=0.4, surfaces=s)
        fifty()
        fifty(s=None)
        ours = _fastest(fifty, repeat=7) / 50
        theirs = _fastest(lambda m=method: fifty(m, None), repeat=7) / 50
        counts = (reduce(kg, method, max_deviation=0.4, surfaces=kitchen).n_components,
                  reduce(kg, method, max_deviation=0.4).n_components)
        rows.append(row(f"{method} kitchen-like 72 sightings, deviation 0.4 m, kitchen's support"
                        " surfaces, per call", ours, peer="the same reduction without surfaces",
                        peer_seconds=theirs,
                        notes=f"clusters with / without: {counts}; {_load()}"))
    return rows


def bench_west(quick: bool) -> list[dict[str, Any]]:
    n = 1000
    g = random_mixture(n)
    reduce(random_mixture(20), "west", n_components=2)
    ours = _fastest(lambda: reduce(g, "west", n_components=10), repeat=7)
    cpu = _cpu(lambda: reduce(g, "west", n_components=10), repeat=7)
    cached = _fastest(lambda: cached_numpy_west(g, 10), repeat=3)
    same = set(cached_numpy_west(g, 10)) == set(reduce(g, "west", n_components=10).members)
    return [row(f"west {n} -> 10 components, 3-D (numba)", ours, peer="cached numpy West",
                peer_seconds=cached, target=">= 10x the cached numpy version",
                notes=f"same clusters as the numpy version: {same}; {cpu}; {_load()}")]


def _cross_updates(n: int, target: int = 10) -> int:
    """Overlap integrals of Williams' cross-term updates, n -> target on a dense mixture:
    three per live pair apart from the merged two, at every merge but the last."""
    return sum(3 * (c - 2) * (c - 3) // 2 for c in range(target + 2, n + 1))


def bench_williams(quick: bool) -> list[dict[str, Any]]:
    reduce(random_mixture(20), "williams", n_components=2)
    peer_n = 100
    small = random_mixture(peer_n)
    ours_small = _fastest(lambda: reduce(small, "williams", n_components=10), repeat=3)
    peer = _fastest(lambda: numpy_williams(small, 10), repeat=1 if quick else 2)
    same = set(numpy_williams(small, 10)) == set(reduce(small, "williams",
                                                         n_components=10).members)
    n = 200 if quick else 1000
    g = random_mixture(n)
    start = time.process_time()
    ours = _wall(lambda: reduce(g, "williams", n_components=10))
    cpu = time.process_time() - start
    return [
        row(f"williams {peer_n} -> 10 components, 3-D (numba, cached ISE terms)", ours_small,
            peer="numpy, same algorithm", peer_seconds=peer,
            notes=f"same clusters as the numpy version: {same}; {_load()}"),
        row(f"williams {n} -> 10 components, 3-D (numba, cached ISE terms)", ours,
            target="< 5 s at 1000 -> 10",
            notes=f"one run, CPU time {cpu:.3g} s; O(n^3) overlap integrals on a dense"
                  f" mixture: {_cross_updates(n):.3g} in the cross-term updates alone (the"
                  f" full run times 1000 -> 10); {_load()}"),
    ]


def _same_mixture(components: Any, reduced: Any) -> bool:
    """pytcl's reduced components and ours are the same Gaussians (weights aside: pytcl
    normalises them), in any order."""
    theirs = sorted(components, key=lambda c: tuple(c.mean))
    order = np.lexsort(reduced.means.T[::-1])
    return bool(np.allclose(reduced.means[order], [c.mean for c in theirs], rtol=1e-9,
                            atol=1e-12)
                and np.allclose(reduced.covariances[order], [c.covariance for c in theirs],
                                rtol=1e-9, atol=1e-12))


def bench_pytcl(quick: bool) -> list[dict[str, Any]]:
    from pytcl.clustering import GaussianComponent, reduce_mixture_runnalls, reduce_mixture_west

    rows = []
    for method, n, peer in (("runnalls", 60, reduce_mixture_runnalls),
                            ("west", 300, reduce_mixture_west)):
        g = random_mixture(n)
        components = [GaussianComponent(float(w), m, c)
                      for w, m, c in zip(g.weights, g.means, g.covariances, strict=True)]
        reduce(random_mixture(20), method, n_components=2)
        ours = _fastest(lambda m=method, g=g: reduce(g, m, n_components=10), repeat=7)
        theirs = _fastest(lambda p=peer, c=components: p(c, 10), repeat=1 if quick else 2)
        same = _same_mixture(peer(components, 10).components, reduce(g, method,
                                                                      n_components=10))
        rows.append(row(f"{method} {n} -> 10 components, 3-D vs pytcl (nrl-tracker)", ours,
                        peer=f"pytcl.clustering.reduce_mixture_{method}", peer_seconds=theirs,
                        notes=f"same reduced mixture as pytcl: {same}; {_load()}"))
    return rows


def bench_small(quick: bool) -> list[dict[str, Any]]:
    g = memory_mixture()
    rows = []
    for method in ("west", "runnalls", "williams"):
        def fifty(m: str = method) -> None:
            for _ in range(50):
                reduce(g, m, n_components=5)
        fifty()
        seconds = _fastest(fifty, repeat=7) / 50
        cpu = _cpu(fifty, repeat=7, per=50)
        rows.append(row(f"{method} 10 -> 5 components, 4-D, per call", seconds,
                        target="< 0.3 ms per call",
                        notes=f"fastest of 7 x 50 calls; {cpu}; {_load()}"))
    return rows


def _corpus(folder: Path, n_lines: int, n_files: int) -> list[Path]:
    common = CommonSense.table_i()
    weights = {o: common.distribution(o) for o in common.objects}
    preps = {loc: {"in": 0.7, "on": 0.2, "from": 0.1} for loc in common.locations}
    paths = [folder / f"arcs-{i}.gz" for i in range(n_files)]
    write_synthetic_arcs(paths, np.random.default_rng(0), weights, preps, n_lines=n_lines,
                         n_pool=20000, fractions={"match": 0.05, "no_location": 0.05,
                                                  "decoy": 0.1, "malformed": 0.01,
                                                  "filler": 0.79})
    return paths


def bench_counting(quick: bool) -> list[dict[str, Any]]:
    common = CommonSense.table_i()
    n_lines = 1_000_000 if quick else 4_000_000
    with tempfile.TemporaryDirectory(prefix="bench-spatial-") as tmp:
        folder = Path(tmp)
        (folder / "one").mkdir()
        (folder / "four").mkdir()
        one = _corpus(folder / "one", n_lines, 1)[0]
        four = _corpus(folder / "four", n_lines, 4)
        objects, locations = list(common.objects), list(common.locations)
        count_corpus([one], objects, locations)  # load the kernels
        ours = median_seconds(lambda: count_corpus([one], objects, locations), repeat=3,
                              warmup=0)
        zcat = median_seconds(lambda: subprocess.run(f"zcat {one} | wc -l", shell=True,
                                                     check=True, capture_output=True),
                              repeat=3, warmup=0)
        loop = _wall(lambda: python_gzip_loop(one, {o.encode() for o in objects},
                                              {loc.encode() for loc in locations}))
        one_worker = median_seconds(lambda: count_corpus(four, objects, locations), repeat=2,
                                    warmup=0)
        two_workers = median_seconds(lambda: count_corpus(four, objects, locations,
                                                          n_workers=2), repeat=2, warmup=1)
    rate = n_lines / ours
    return [
        row(f"count pattern (7), {n_lines / 1e6:g} M lines gzip, 1 worker", ours,
            peer="zcat FILE | wc -l", peer_seconds=zcat, target="at least as fast as zcat",
            notes=f"{rate / 1e6:.2f} M lines/s; zcat | wc -l {n_lines / zcat / 1e6:.2f} M lines/s"),
        row(f"count pattern (7), {n_lines / 1e6:g} M lines gzip, vs Python gzip loop", ours,
            peer="gzip.open + split loop", peer_seconds=loop,
            notes=f"Python loop {n_lines / loop / 1e6:.2f} M lines/s"),
        row(f"count pattern (7), 4 gzip files ({n_lines / 1e6:g} M lines), 2 workers vs 1",
            two_workers, peer="1 worker", peer_seconds=one_worker,
            notes=f"{n_lines / two_workers / 2e6:.2f} M lines/s per worker with 2 workers"),
    ]


def run(quick: bool) -> list[dict[str, Any]]:
    return (bench_small(quick) + bench_runnalls(quick) + bench_surfaces(quick) + bench_west(quick)
            + bench_williams(quick) + bench_pytcl(quick) + bench_counting(quick))

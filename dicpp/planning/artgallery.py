"""Art Gallery: greedy set cover of a zone's ground cells by viewpoints at one level.

Thesis section 4.1.1, Algorithm 1: repeatedly pick the viewpoint that sees the most
still-uncovered target ground cells, until no viewpoint adds anything.

Tie rule (the thesis's "one is selected randomly", made reproducible)
---------------------------------------------------------------------
Before the first step, ``np.random.default_rng(seed).permutation(n)`` gives every
row ``v`` of the matrix (every candidate set, whether allowed or not) a distinct
priority ``priority[v]``; among the candidates of maximum gain the one with the
*smallest* priority is taken. The priorities are drawn once, not at every step, so
a plain brute-force greedy with the same rule reproduces the choice sequence
exactly, and the same seed always gives the same answer.

Two layers:

* `greedy_set_cover` works on a plain boolean (candidates x elements) matrix;
  `set_cover` runs it or one of the options beyond the thesis (`AgpMethod`):
  ``reduced`` (the greedy cover, redundant points removed, 2-for-1 swaps) and
  ``exact`` (the integer programme, within a node limit), both in
  `dicpp.planning.setcover`.
* `art_gallery` maps a zone footprint and a level's coverage sets
  (a `dicpp.geometry.sensing.Coverage`) onto it and back to grid cells.

Whatever the method, the chosen sets come in greedy order: the greedy's own choices,
or, for the other methods, the greedy run again over the chosen sets only (same
priorities), so ``gains`` stays non-increasing and every chosen set has a gain.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sp

from dicpp._validators import check_choice, check_int
from dicpp.errors import CoverInputError
from dicpp.planning import _artgallery_kernels
from dicpp.planning.options import AGP_NODE_LIMIT, AgpMethod
from dicpp.planning.setcover import improve_cover, solve_cover

if TYPE_CHECKING:
    from dicpp.geometry.sensing import Coverage

__all__ = [
    "ArtGalleryResult",
    "SetCoverResult",
    "art_gallery",
    "greedy_set_cover",
    "set_cover",
]


@dataclass(frozen=True, eq=False)
class SetCoverResult:
    """Outcome of `greedy_set_cover`.

    Attributes
    ----------
    chosen : ndarray of int64, shape (s,)
        Row indices of the chosen sets, in choice order.
    gains : ndarray of int64, shape (s,)
        Number of targets newly covered by each choice (strictly decreasing is not
        guaranteed, non-increasing is; every entry is >= 1).
    covered : ndarray of bool, shape (m,)
        Targets covered by the chosen sets (a subset of the targets: a non-target
        column seen by a chosen set is not marked).
    uncovered : ndarray of int64, shape (u,)
        Column indices of the targets that no allowed candidate covers, ascending.
        ``covered`` and ``uncovered`` partition the targets.
    method : str
        The `AgpMethod` that chose the sets ("greedy", "reduced" or "exact").
    bound : int
        Proven lower bound on the size of any cover of the coverable targets (exact:
        the solver's bound; otherwise 0, nothing proven).
    optimal : bool
        True when ``bound`` equals the size (no smaller cover exists).
    solver : str
        Who chose: "greedy", "reduced", or the exact solver ("highs", "gurobi", and
        "(start kept)" when it found nothing smaller than the reduced cover).
    status : str
        How the exact solve ended ("" for the other methods).
    gain_updates : int
        Gain decrements made by the greedy kernel, summed over its calls (``reduced``
        and ``exact`` call it again on the chosen sets): the same on every machine.
    nodes : int
        Branch-and-bound nodes of the exact solve (0 for the other methods).
    """

    chosen: np.ndarray
    gains: np.ndarray
    covered: np.ndarray
    uncovered: np.ndarray
    method: str = "greedy"
    bound: int = 0
    optimal: bool = False
    solver: str = "greedy"
    status: str = ""
    gain_updates: int = 0
    nodes: int = 0

    def __len__(self) -> int:
        return int(self.chosen.size)


@dataclass(frozen=True, eq=False)
class ArtGalleryResult:
    """Outcome of `art_gallery` at one level.

    Attributes
    ----------
    level : int
        Level of the viewpoints.
    viewpoints : ndarray of int64, shape (s, 3)
        Chosen viewpoints as (level, row, col), in choice order.
    indices : ndarray of int64, shape (s,)
        The same viewpoints as row indices into ``cov.viewpoints`` / ``cov.matrix``.
    gains : ndarray of int64, shape (s,)
        Target ground cells newly covered by each choice.
    uncovered : ndarray of int64, shape (u, 2)
        (row, col) of the target ground cells that no viewpoint of this level inside
        the zone can see, in row-major order (for TwoHeights: cover these at K).
    covered : ndarray of bool, shape (R, C)
        Target ground cells covered by the chosen viewpoints. Cells outside the
        targets are False even when a chosen viewpoint sees them.
    method, bound, optimal, solver, status, gain_updates, nodes
        As in `SetCoverResult`.
    """

    level: int
    viewpoints: np.ndarray
    indices: np.ndarray
    gains: np.ndarray
    uncovered: np.ndarray
    covered: np.ndarray
    method: str = "greedy"
    bound: int = 0
    optimal: bool = False
    solver: str = "greedy"
    status: str = ""
    gain_updates: int = 0
    nodes: int = 0

    def __len__(self) -> int:
        return int(self.indices.size)


def _as_csr(matrix) -> sp.csr_matrix:
    if sp.issparse(matrix):
        m = sp.csr_matrix(matrix, dtype=bool)
    else:
        a = np.asarray(matrix)
        if a.ndim != 2:
            raise CoverInputError(f"matrix: must be 2-D, got shape {a.shape}")
        m = sp.csr_matrix(a.astype(bool, copy=False))
    # Stored False entries or duplicate entries would be counted as coverage by the
    # index arithmetic below; repair them on a copy, never on the caller's matrix.
    if not m.has_canonical_format or (m.nnz and not m.data.all()):
        m = m.copy()
        m.sum_duplicates()
        m.eliminate_zeros()
    return m


def _mask(mask, size: int, name: str) -> np.ndarray:
    if mask is None:
        return np.ones(size, dtype=bool)
    a = np.asarray(mask)
    if a.dtype != bool:
        raise CoverInputError(f"{name}: must be a boolean mask, got dtype {a.dtype}")
    if a.shape != (size,):
        raise CoverInputError(f"{name}: must have shape ({size},), got {a.shape}")
    return a


def greedy_set_cover(matrix, targets=None, candidates=None, *, seed: int = 0) -> SetCoverResult:
    """Greedy set cover with a seeded, reproducible tie-break.

    Repeatedly choose the allowed row covering the most still-uncovered targets;
    among rows of equal gain take the one of smallest priority, where the priorities
    are ``np.random.default_rng(seed).permutation(n)`` drawn once over all ``n``
    rows. Stop when no allowed row covers a new target. The result has at most
    H(d) times the optimal number of sets, d the largest number of targets in one
    set (H the harmonic number, H(d) <= 1 + ln d).

    Parameters
    ----------
    matrix : scipy sparse matrix or array_like of bool, shape (n, m)
        ``matrix[v, e]`` is True when set ``v`` covers element ``e``.
    targets : ndarray of bool, shape (m,), optional
        Elements to cover (default: all).
    candidates : ndarray of bool, shape (n,), optional
        Sets that may be chosen (default: all).
    seed : int
        Seed of the tie-break priorities.

    Returns
    -------
    SetCoverResult

    Raises
    ------
    CoverInputError
        If ``matrix`` is not 2-D or a mask has the wrong shape or dtype.

    Notes
    -----
    Gains are kept in one vector and, after each choice, decremented through the
    transposed (column-wise) entries of the newly covered elements only, so the total
    update work is O(nnz); each step adds an O(n) argmax. The work runs in a numba
    kernel (`dicpp.planning._artgallery_kernels.greedy`); its twin
    `dicpp.planning._artgallery_reference.greedy` is the same algorithm in numpy.

    Examples
    --------
    >>> m = np.array([[1, 1, 0, 0, 0], [0, 1, 1, 1, 0], [0, 0, 1, 0, 0]], bool)
    >>> r = greedy_set_cover(m)
    >>> r.chosen.tolist(), r.gains.tolist(), r.uncovered.tolist()
    ([1, 0], [3, 1], [4])
    """
    csr = _as_csr(matrix)
    n, m = csr.shape
    tgt = _mask(targets, m, "targets")
    cand = _mask(candidates, n, "candidates")
    return _greedy(csr, tgt, cand, _priority(n, seed))


def _priority(n: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).permutation(n).astype(np.int64)


def _greedy(csr, tgt, cand, priority, **fields) -> SetCoverResult:
    chosen, gains, unc, updates = _artgallery_kernels.greedy(
        csr.indptr,
        csr.indices,
        csr.shape[1],
        np.ascontiguousarray(tgt),
        np.ascontiguousarray(cand),
        priority,
    )
    return SetCoverResult(
        chosen=chosen,
        gains=gains,
        covered=tgt & ~unc,
        uncovered=np.flatnonzero(unc).astype(np.int64),
        gain_updates=int(updates),
        **fields,
    )


def set_cover(
    matrix,
    targets=None,
    candidates=None,
    *,
    method: AgpMethod | str = AgpMethod.greedy,
    node_limit: int = AGP_NODE_LIMIT,
    seed: int = 0,
) -> SetCoverResult:
    """A set cover by ``method``: the greedy, the greedy improved, or the exact minimum.

    * ``greedy``: `greedy_set_cover`.
    * ``reduced``: the greedy cover with its redundant sets removed and 2-for-1 swaps
      (`dicpp.planning.setcover.improve_cover`); never larger than the greedy's.
    * ``exact``: the fewest allowed sets covering every coverable target, an integer
      programme started from the reduced cover and stopped after ``node_limit``
      branch-and-bound nodes (`dicpp.planning.setcover.solve_cover`); never larger
      than the reduced cover, with the solver's lower bound in ``bound``.

    Targets no allowed set covers are left out (``uncovered``), as for the greedy.
    The same arguments give the same cover.

    Parameters
    ----------
    matrix, targets, candidates, seed
        As in `greedy_set_cover` (``seed`` also seeds the exact solver).
    method : AgpMethod or str
        "greedy", "reduced" or "exact".
    node_limit : int
        Branch-and-bound nodes of ``exact`` (a count, so the result repeats), >= 1.

    Returns
    -------
    SetCoverResult
        The sets in greedy order over the chosen ones (module docstring).

    Raises
    ------
    CoverInputError
        As `greedy_set_cover`, or on an unknown method or a node limit below 1.

    Examples
    --------
    >>> m = np.array([[1, 1, 0, 1, 1, 0], [1, 1, 1, 0, 0, 0], [0, 0, 0, 1, 1, 1]], bool)
    >>> [len(set_cover(m, method=k)) for k in ("greedy", "reduced", "exact")]
    [3, 2, 2]
    >>> r = set_cover(m, method="exact"); r.chosen.tolist(), r.bound, r.optimal
    ([1, 2], 2, True)
    """
    how = AgpMethod(str(check_choice(method, tuple(AgpMethod), "method", CoverInputError)))
    limit = check_int(node_limit, 1, "node_limit", CoverInputError)
    csr = _as_csr(matrix)
    n, m = csr.shape
    tgt = _mask(targets, m, "targets")
    cand = _mask(candidates, n, "candidates")
    priority = _priority(n, seed)
    first = _greedy(csr, tgt, cand, priority)
    if how is AgpMethod.greedy:
        return first
    chosen = improve_cover(csr, tgt, cand, first.chosen, priority)
    extra = {"method": how.value, "solver": how.value}
    nodes = 0
    if how is AgpMethod.exact:
        res = solve_cover(csr, tgt, cand, chosen, priority, node_limit=limit, seed=seed)
        chosen = res.chosen
        nodes = res.nodes
        extra.update(bound=res.bound, solver=res.solver, status=res.status)
    keep = np.zeros(n, dtype=bool)
    keep[chosen] = True
    out = _greedy(csr, tgt, keep, priority, **extra)
    if out.uncovered.size != first.uncovered.size:
        # Unreachable while the improvements keep covers; guards the claim above.
        raise RuntimeError("set_cover: an improved cover lost coverage")
    return dataclasses.replace(out, optimal=out.bound >= len(out), nodes=int(nodes),
                               gain_updates=first.gain_updates + out.gain_updates)  # fmt: skip


def _cells_mask(cells: np.ndarray, mask: np.ndarray, name: str) -> np.ndarray:
    cells = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
    r, c = mask.shape
    if cells.size and (cells.min() < 0 or cells[:, 0].max() >= r or cells[:, 1].max() >= c):
        raise CoverInputError(f"cov.{name}: some cells lie outside the {r} x {c} zone_mask")
    return mask[cells[:, 0], cells[:, 1]]


def art_gallery(
    cov: Coverage,
    zone_mask: np.ndarray,
    *,
    targets: np.ndarray | None = None,
    seed: int = 0,
    method: AgpMethod | str = AgpMethod.greedy,
    node_limit: int = AGP_NODE_LIMIT,
) -> ArtGalleryResult:
    """Covering viewpoints at one level for the ground of one zone (thesis Algorithm 1).

    Candidates are the free voxels of ``cov.level`` whose (row, col) lies inside
    ``zone_mask``; targets are the free ground cells inside ``zone_mask`` (or, if
    ``targets`` is given, those of them that are also True in ``targets``). Only
    zone cells count as targets: a viewpoint near the border may also see ground
    outside the zone, and that is neither rewarded in the gains nor reported in
    ``covered``.

    Parameters
    ----------
    cov : dicpp.geometry.sensing.Coverage
        Coverage sets of one level: ``level``, ``viewpoints`` (n, 2), ``ground``
        (m, 2) and the (n, m) boolean ``matrix``.
    zone_mask : ndarray of bool, shape (R, C)
        Footprint of the zone.
    targets : ndarray of bool, shape (R, C), optional
        Ground cells still to cover, e.g. what an upper level left uncovered
        (TwoHeights calls ArtGallery at K this way). Intersected with the zone's
        free ground; non-ground cells in it are ignored.
    seed : int
        Tie-break seed (see `greedy_set_cover`).
    method : AgpMethod or str
        The set cover (`set_cover`): the thesis's "greedy" (default), "reduced" or
        "exact".
    node_limit : int
        Branch-and-bound nodes of "exact".

    Returns
    -------
    ArtGalleryResult

    Raises
    ------
    CoverInputError
        If a mask has the wrong shape or dtype, or ``cov`` has cells outside the mask
        or a matrix of the wrong shape.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> cov = SimpleNamespace(
    ...     level=1,
    ...     viewpoints=np.array([[0, 0], [0, 1]]),
    ...     ground=np.array([[0, 0], [0, 1]]),
    ...     matrix=sp.csr_matrix(np.array([[1, 0], [1, 1]], bool)),
    ... )
    >>> r = art_gallery(cov, np.ones((1, 2), bool))
    >>> r.viewpoints.tolist(), r.uncovered.tolist()
    ([[1, 0, 1]], [])
    """
    zone = np.asarray(zone_mask)
    if zone.dtype != bool or zone.ndim != 2:
        raise CoverInputError(
            f"zone_mask: must be a 2-D boolean mask, got dtype {zone.dtype}, shape {zone.shape}"
        )
    ground = np.asarray(cov.ground, dtype=np.int64).reshape(-1, 2)
    views = np.asarray(cov.viewpoints, dtype=np.int64).reshape(-1, 2)
    if tuple(cov.matrix.shape) != (len(views), len(ground)):
        raise CoverInputError(
            f"cov.matrix: shape {tuple(cov.matrix.shape)} does not match "
            f"{len(views)} viewpoints x {len(ground)} ground cells"
        )
    tgt = _cells_mask(ground, zone, "ground")
    if targets is not None:
        t = np.asarray(targets)
        if t.dtype != bool or t.shape != zone.shape:
            raise CoverInputError(
                f"targets: must be a boolean mask of shape {zone.shape}, "
                f"got dtype {t.dtype}, shape {t.shape}"
            )
        tgt &= t[ground[:, 0], ground[:, 1]]
    cand = _cells_mask(views, zone, "viewpoints")

    res = set_cover(cov.matrix, tgt, cand, method=method, node_limit=node_limit, seed=seed)

    level = int(cov.level)
    vp = np.empty((res.chosen.size, 3), dtype=np.int64)
    vp[:, 0] = level
    vp[:, 1:] = views[res.chosen]
    covered = np.zeros(zone.shape, dtype=bool)
    cg = ground[res.covered]
    covered[cg[:, 0], cg[:, 1]] = True
    return ArtGalleryResult(
        level=level,
        viewpoints=vp,
        indices=res.chosen,
        gains=res.gains,
        uncovered=ground[res.uncovered],
        covered=covered,
        method=res.method,
        bound=res.bound,
        optimal=res.optimal,
        solver=res.solver,
        status=res.status,
        gain_updates=res.gain_updates,
        nodes=res.nodes,
    )

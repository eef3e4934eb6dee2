"""One way to run a Gurobi model: silent, single-threaded, seeded, disposed, never raising.

Gurobi is optional, and the licence shipped with the pip wheel is size-limited: it
refuses a model of more than 2000 variables or constraints with GurobiError 10010
("Model too large for size-limited license"). Every engine that solves with Gurobi
(`dicpp.tsp`'s DFJ, `dicpp.planning.setcover`'s exact cover) opens its model with
`GurobiModel`, which

* says why Gurobi cannot run instead of raising: gurobipy missing, disabled by
  ``DICPP_DISABLE_GUROBI=1`` (`disabled`), no licence, or a model the licence refused
  (`Refusal`);
* remembers, per engine (`LicenceMemo`), the smallest model size the licence refused,
  so a larger one is not built again only to hear error 10010 again;
* makes the model silent (``OutputFlag`` 0 on its Env), on one thread and with a fixed
  ``Seed``, so that under a work or node limit the answer repeats;
* disposes of the Model and its Env on exit, whatever happened.

Examples
--------
>>> memo = LicenceMemo()
>>> with GurobiModel("toy", size=1, memo=memo, seed=3) as run:
...     if run.model is not None:
...         x = run.model.addVar(obj=1.0, lb=2.0)
...         run.model.optimize()
...         print(run.model.ObjVal)
...     else:
...         print(2.0)          # gurobipy missing or disabled: same line
2.0
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from enum import StrEnum

__all__ = [
    "LICENCE_TOO_SMALL",
    "PIP_LICENCE_LIMIT",
    "GurobiModel",
    "LicenceMemo",
    "Refusal",
    "Why",
    "available",
    "disabled",
    "import_gurobipy",
]

#: Variables/constraints allowed by the size-limited licence shipped with the pip wheel.
PIP_LICENCE_LIMIT = 2000
#: Gurobi's error number for a model over the size-limited licence.
LICENCE_TOO_SMALL = 10010


def disabled() -> bool:
    """True when ``DICPP_DISABLE_GUROBI`` is set to a non-empty value other than ``0``."""
    return os.environ.get("DICPP_DISABLE_GUROBI", "").strip() not in ("", "0")


class Why(StrEnum):
    """Why a `GurobiModel` did not (or could not finish to) solve."""

    disabled = "disabled"        # DICPP_DISABLE_GUROBI
    missing = "missing"          # gurobipy not importable
    known_too_large = "known"    # the memo says the licence refuses this size
    too_large = "too_large"      # GurobiError 10010 now
    error = "error"              # any other GurobiError (no licence, ...)


@dataclass(frozen=True)
class Refusal:
    """Why Gurobi did not run a model: `Why`, and the error's text and number if any."""

    why: Why
    detail: str = ""
    errno: int | None = None

    @property
    def unavailable(self) -> bool:
        """Gurobi cannot run at all here (disabled or not importable)."""
        return self.why in (Why.disabled, Why.missing)


def import_gurobipy():
    """(gurobipy, None), or (None, the `Refusal` saying why it is not usable)."""
    if disabled():
        return None, Refusal(Why.disabled)
    try:
        import gurobipy
    except ImportError as exc:
        return None, Refusal(Why.missing, str(exc))
    return gurobipy, None


def available() -> bool:
    """True when gurobipy is importable and not disabled (says nothing of the licence)."""
    return import_gurobipy()[0] is not None


class LicenceMemo:
    """The smallest model size (the larger of variables and constraints, or an engine's
    own measure) that the licence refused in this process.

    >>> m = LicenceMemo(); m.refused(2500); m.refused(3000)
    >>> m.refuses(2400), m.refuses(2500), m.smallest
    (False, True, 2500)
    """

    def __init__(self) -> None:
        self.smallest: int | None = None

    def refuses(self, size: int) -> bool:
        """True when a model of ``size`` is known to be too large."""
        return self.smallest is not None and size >= self.smallest

    def refused(self, size: int) -> None:
        """Record that the licence refused a model of ``size``."""
        self.smallest = size if self.smallest is None else min(self.smallest, size)

    def forget(self) -> None:
        """Forget every refusal (a test that must really build a large model)."""
        self.smallest = None


class GurobiModel:
    """Context manager of one Gurobi model: ``run.model`` is None when Gurobi cannot run.

    Parameters
    ----------
    name : str
        The model's name.
    size : int
        Its size for ``memo`` (the same measure for every model of one engine).
    memo : LicenceMemo
        The engine's memo of licence refusals.
    seed : int
        Gurobi's ``Seed`` (reduced modulo 2e9, Gurobi's range).

    On entry the Env is started silent and the model gets ``Threads = 1`` and ``Seed``;
    the caller sets its own limits, builds and optimises inside the ``with``. A
    ``GurobiError`` raised there ends the block: ``run.refusal`` then says why (a
    refusal of the licence is remembered in ``memo``). On exit Model and Env are
    disposed. ``run.gp`` is the gurobipy module when it imported.
    """

    def __init__(self, name: str, *, size: int, memo: LicenceMemo, seed: int) -> None:
        self.name, self.size, self.memo, self.seed = name, int(size), memo, int(seed)
        self.gp = self.model = self._env = None
        self.refusal: Refusal | None = None

    def __enter__(self) -> GurobiModel:
        gp, self.refusal = import_gurobipy()
        if gp is None:
            return self
        self.gp = gp
        if self.memo.refuses(self.size):
            self.refusal = Refusal(Why.known_too_large)
            return self
        try:
            self._env = gp.Env(empty=True)
            self._env.setParam("OutputFlag", 0)
            self._env.start()
            self.model = gp.Model(self.name, env=self._env)
            # One thread and a work or node (not time) limit: Gurobi is then deterministic.
            self.model.Params.Threads = 1
            self.model.Params.Seed = self.seed % 2_000_000_000
        except gp.GurobiError as exc:
            self._refuse(exc)
            self._dispose()
        return self

    def __exit__(self, tp, exc, tb) -> bool:
        self._dispose()
        if self.gp is not None and isinstance(exc, self.gp.GurobiError):
            self._refuse(exc)
            return True
        return False

    def _refuse(self, exc) -> None:
        errno = getattr(exc, "errno", None)
        if errno == LICENCE_TOO_SMALL:
            self.memo.refused(self.size)
            self.refusal = Refusal(Why.too_large, str(exc), errno)
        else:
            self.refusal = Refusal(Why.error, str(exc), errno)

    def _dispose(self) -> None:
        if self.model is not None:
            self.model.dispose()
            self.model = None
        if self._env is not None:
            self._env.dispose()
            self._env = None

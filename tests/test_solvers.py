"""dicpp._solvers: the one Gurobi lifecycle (refusals, licence memo, disposal) and HiGHS factory."""

import sys

import numpy as np
import pytest
import scipy.sparse as sp

from dicpp._solvers import gurobi
from dicpp._solvers.gurobi import GurobiModel, LicenceMemo, Why
from dicpp._solvers.highs import new_highs
from dicpp.planning import setcover
from dicpp.tsp import _gurobi as tsp_gurobi

needs_gurobi = pytest.mark.skipif(not gurobi.available(), reason="gurobipy unusable here")


def test_the_memo_keeps_the_smallest_refused_size():
    m = LicenceMemo()
    assert not m.refuses(10**9)
    m.refused(3000)
    m.refused(2500)
    m.refused(4000)
    assert m.smallest == 2500 and m.refuses(2500) and not m.refuses(2499)
    m.forget()
    assert not m.refuses(10**9)


@pytest.mark.parametrize(("value", "off"), [("1", True), ("yes", True), ("0", False),
                                            ("", False), (" 0 ", False)])
def test_disable_variable(monkeypatch, value, off):
    monkeypatch.setenv("DICPP_DISABLE_GUROBI", value)
    assert gurobi.disabled() is off
    if off:
        assert not gurobi.available()
        with GurobiModel("m", size=1, memo=LicenceMemo(), seed=0) as run:
            assert run.model is None
        assert run.refusal.why is Why.disabled and run.refusal.unavailable


def test_gurobipy_missing_is_a_refusal_not_an_error(monkeypatch):
    monkeypatch.delenv("DICPP_DISABLE_GUROBI", raising=False)
    monkeypatch.setitem(sys.modules, "gurobipy", None)
    with GurobiModel("m", size=1, memo=LicenceMemo(), seed=0) as run:
        assert run.model is None
    assert run.refusal.why is Why.missing and "gurobipy" in run.refusal.detail


@needs_gurobi
def test_the_model_is_silent_one_thread_seeded_and_disposed(capfd):
    with GurobiModel("m", size=1, memo=LicenceMemo(), seed=2_000_000_007) as run:
        model = run.model
        assert model.Params.Threads == 1 and model.Params.Seed == 7
        assert model.Params.OutputFlag == 0
        model.addVar(obj=1.0, lb=3.0)
        model.optimize()
        assert model.ObjVal == 3.0
    assert run.model is None and run.refusal is None
    assert capfd.readouterr().out == ""
    with pytest.raises(gurobi.import_gurobipy()[0].GurobiError, match="freed"):
        model.ObjVal  # noqa: B018  (disposed on exit)


@needs_gurobi
def test_other_exceptions_pass_through_after_disposal():
    with pytest.raises(KeyError), GurobiModel("m", size=1, memo=LicenceMemo(), seed=0) as run:
        raise KeyError("x")
    assert run.model is None and run.refusal is None


def _big_model(run, nvars):
    x = run.model.addMVar(nvars, obj=1.0, lb=0.0, ub=1.0)
    run.model.addConstr(x.sum() >= 1)
    run.model.optimize()
    return float(run.model.ObjVal)


@needs_gurobi
def test_a_licence_refusal_is_remembered_and_not_built_again():
    memo = LicenceMemo()
    with GurobiModel("big", size=2500, memo=memo, seed=0) as run:
        value = _big_model(run, 2500)
    if run.refusal is None:
        pytest.skip(f"this Gurobi licence takes 2500 variables (objective {value})")
    assert run.refusal.why is Why.too_large and run.refusal.errno == 10010
    assert memo.smallest == 2500
    with GurobiModel("bigger", size=2600, memo=memo, seed=0) as again:
        assert again.model is None              # known: no Env was even started
    assert again.refusal.why is Why.known_too_large
    with GurobiModel("small", size=10, memo=memo, seed=0) as small:
        assert _big_model(small, 10) == 1.0     # a small model still runs


def test_the_engines_share_the_lifecycle_not_the_memo():
    """TSP and set cover each keep their own memo (their sizes are measured differently)."""
    assert isinstance(tsp_gurobi.LICENCE, LicenceMemo)
    assert isinstance(setcover.LICENCE, LicenceMemo)
    assert tsp_gurobi.LICENCE is not setcover.LICENCE


def test_set_cover_words_for_each_refusal(monkeypatch):
    shape = (3000, 2100)
    words = {why: setcover._refusal_words(gurobi.Refusal(why, "x", 7), shape) for why in Why}
    assert words[Why.disabled] == words[Why.missing] == "gurobi unavailable"
    assert words[Why.too_large] == "gurobi: model of 3000 x 2100 too large for its licence"
    assert "earlier try" in words[Why.known_too_large]
    assert words[Why.error] == "gurobi unavailable: GurobiError 7"


def test_set_cover_falls_back_to_highs_when_gurobi_is_disabled(monkeypatch):
    monkeypatch.setenv("DICPP_DISABLE_GUROBI", "1")
    m = sp.csr_matrix(np.array([[1, 1, 0, 0], [0, 0, 1, 1], [1, 0, 1, 0], [0, 1, 0, 1]], bool))
    s = setcover.solve_cover(m, np.ones(4, bool), np.ones(4, bool), [0, 1, 2], np.arange(4),
                             node_limit=100, seed=0)
    assert s.solver == "highs" and s.optimal and len(s.chosen) == 2
    assert s.status == "highs: optimal; gurobi unavailable"


def test_new_highs_is_silent_one_thread_seeded(capfd):
    h = new_highs(seed=2_147_483_649)
    assert h.getOptionValue("threads")[1] == 1
    assert h.getOptionValue("random_seed")[1] == 2
    assert h.getOptionValue("output_flag")[1] is False
    assert capfd.readouterr().out == ""

"""dicpp.campaign.joblog: a job's records are collected without changing what the user sees."""

from __future__ import annotations

import io
import logging

import pytest

from dicpp.campaign.joblog import recording


@pytest.fixture
def streams():
    """``dicpp`` at WARNING with a stream handler on it, one on ``dicpp.planning`` (no level
    of its own), one on the root logger, and ``dicpp.tsp`` set to DEBUG by the user."""
    names = ("dicpp", "dicpp.planning", "", "dicpp.tsp")
    loggers = [logging.getLogger(n) for n in names]
    saved = [(lg.level, lg.propagate, list(lg.handlers)) for lg in loggers]
    out = {"dicpp": io.StringIO(), "dicpp.planning": io.StringIO(), "root": io.StringIO()}
    for lg, stream in zip(loggers[:3], out.values(), strict=True):
        lg.addHandler(logging.StreamHandler(stream))
    loggers[0].setLevel(logging.WARNING)
    loggers[1].setLevel(logging.NOTSET)
    loggers[3].setLevel(logging.DEBUG)
    yield out
    for lg, (level, propagate, handlers) in zip(loggers, saved, strict=True):
        lg.setLevel(level)
        lg.propagate = propagate
        for h in [h for h in lg.handlers if h not in handlers]:
            lg.removeHandler(h)


def test_recording_shows_the_user_only_what_the_configuration_shows(streams):
    zones = logging.getLogger("dicpp.planning.zones")
    with recording() as rec:  # what run_job does around a job
        zones.info("west (type 1): cost 12.0")
        zones.warning("east: level 5 sees nothing")
        logging.getLogger("dicpp.tsp.x").info("a solver line")
    assert rec.lines == [
        ("INFO", "west (type 1): cost 12.0"),
        ("WARNING", "east: level 5 sees nothing"),
        ("INFO", "a solver line"),
    ]
    # the INFO line of a logger under dicpp's WARNING reaches no handler of the user ...
    assert streams["dicpp"].getvalue() == "east: level 5 sees nothing\na solver line\n"
    assert streams["dicpp.planning"].getvalue() == "east: level 5 sees nothing\n"
    # ... and the handlers above dicpp get what propagation gave them before
    assert streams["root"].getvalue() == "east: level 5 sees nothing\na solver line\n"


def test_recording_leaves_the_configuration_as_it_was(streams):
    top = logging.getLogger("dicpp")
    handlers = [h for lg in (top, logging.getLogger("dicpp.planning"), logging.getLogger())
                for h in lg.handlers]  # fmt: skip
    filters = [list(h.filters) for h in handlers]
    with recording():
        assert top.level == logging.INFO
    assert top.level == logging.WARNING and top.propagate
    assert [list(h.filters) for h in handlers] == filters
    logging.getLogger("dicpp.planning.zones").info("after the job")
    assert streams["dicpp"].getvalue() == streams["root"].getvalue() == ""


def test_the_same_lines_without_recording(streams):
    """What the test above expects is what the configuration shows outside a job."""
    logging.getLogger("dicpp.planning.zones").info("west (type 1): cost 12.0")
    logging.getLogger("dicpp.planning.zones").warning("east: level 5 sees nothing")
    logging.getLogger("dicpp.tsp.x").info("a solver line")
    assert streams["dicpp"].getvalue() == "east: level 5 sees nothing\na solver line\n"
    assert streams["dicpp.planning"].getvalue() == "east: level 5 sees nothing\n"
    assert streams["root"].getvalue() == "east: level 5 sees nothing\na solver line\n"

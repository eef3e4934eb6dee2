"""Progress lines: silent for short loops, then at most one line per interval."""

from __future__ import annotations

import logging

from dicpp._progress import Progress


def _progress(ticks, total=10, every=5.0):
    it = iter(ticks)
    return Progress(logging.getLogger("t"), "job", total, unit="steps", every=every,
                    clock=lambda: next(it))


def test_a_short_loop_logs_nothing():
    p = _progress([0.0, 0.5, 1.0, 4.9])
    assert [p.line(d) for d in (3, 6, 10)] == [None, None, None]


def test_lines_are_spaced_and_estimate_the_time_left():
    # t0 = 0; at t = 5 two of ten steps took 5 s, so eight more take about 20 s
    p = _progress([0.0, 5.0, 6.0, 10.0, 12.0])
    assert p.line(2) == "2/10 steps (20 %), about 20 s left"
    assert p.line(3) is None  # 1 s after the last line
    assert p.line(5) == "5/10 steps (50 %), about 10 s left"
    assert p.line(10) == "10/10 steps (100 %), 12 s"


def test_step_logs_on_the_logger(caplog):
    p = _progress([0.0, 9.0, 9.5])
    with caplog.at_level(logging.INFO, logger="t"):
        p.step(5)
        p.step(10)
    assert caplog.messages == [
        "job: 5/10 steps (50 %), about 9 s left",
        "job: 10/10 steps (100 %), 10 s",
    ]

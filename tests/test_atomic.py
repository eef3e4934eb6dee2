"""Atomic writes (dicpp._atomic): all or nothing, and the mode a plain open() would give."""

from __future__ import annotations

import os
import stat

import pytest

import dicpp._atomic as atomic
from dicpp._atomic import atomic_file, write_text_atomic


@pytest.mark.parametrize("umask", [0o022, 0o077, 0o002])
def test_written_file_mode_follows_umask(tmp_path, umask):
    old = os.umask(umask)
    try:
        write_text_atomic(tmp_path / "a.txt", "x")
        with open(tmp_path / "b.txt", "w") as fh:  # what a plain open gives, same umask
            fh.write("x")
    finally:
        os.umask(old)
    mode = stat.S_IMODE((tmp_path / "a.txt").stat().st_mode)
    assert mode == stat.S_IMODE((tmp_path / "b.txt").stat().st_mode) == 0o666 & ~umask


def test_atomic_file_keeps_the_earlier_file_on_error(tmp_path):
    path = tmp_path / "f.txt"
    path.write_text("old")
    with pytest.raises(ValueError, match="boom"):
        with atomic_file(path, "w") as fh:
            fh.write("new, half written")
            raise ValueError("boom")
    assert path.read_text() == "old" and os.listdir(tmp_path) == ["f.txt"]


@pytest.mark.skipif(not os.path.exists("/proc/self/status"), reason="no /proc (not Linux)")
def test_umask_is_read_without_setting_it(monkeypatch):
    old = os.umask(0o027)
    try:
        def no_umask(_mask):
            raise AssertionError("os.umask called: the umask was changed to read it")

        monkeypatch.setattr(atomic.os, "umask", no_umask)
        assert atomic._umask() == 0o027 and atomic._umask_mode() == 0o640
    finally:
        monkeypatch.undo()
        os.umask(old)


def test_umask_without_proc_falls_back_to_setting_it_back(monkeypatch):
    def no_proc(*_args, **_kwargs):
        raise FileNotFoundError("/proc/self/status")

    old = os.umask(0o037)
    try:
        monkeypatch.setattr(atomic, "open", no_proc, raising=False)
        assert atomic._umask() == 0o037
        assert os.umask(0o037) == 0o037  # and it was put back
    finally:
        os.umask(old)

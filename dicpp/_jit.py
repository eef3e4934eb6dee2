"""The decorator of every compiled kernel: numba's cache, keyed on all kernel sources.

numba stamps a cached kernel with the content of its own source file only, yet the
machine code it stores also holds every compiled function the kernel calls from other
files: `dicpp.geometry._segment_kernels.segment_free` lives inside the cached Theta*,
sensing and tour kernels. Editing it would leave those loading stale code. `kernel`
therefore points numba's cache, for the kernels it decorates and nothing else, at a
directory named by a digest of every kernel source of the package
(``dicpp/**/_*kernels.py`` and this file): change a byte in any of them and every
kernel compiles afresh into a new directory, so no stale code can ever load. Old
directories only take disk space (``make clean-cache`` removes them).

Compiling takes long only once, so it says so: numba announces a compile only on a cache
miss (its ``numba:compile`` event), and `dicpp._jit` listens for those of the kernels
it decorated. The first in a process logs, on this module's logger at INFO, that the
kernels are being compiled once and where they are kept; while compiles follow one
another, a line every few seconds gives how many are done and the seconds they took;
`reporting_compiles` around a warm-up adds the closing line. Loading a cached kernel
logs nothing.

For the digest to cover everything compiled, a kernel module imports only numpy,
numba, the standard library, other kernel modules and this one (a test checks it).
This is also the one place where a layer imports another layer's private module:
`dicpp.planning._tour_kernels` imports `dicpp.geometry._segment_kernels` so that
numba inlines the segment test (and the plain-Python twin
`dicpp.planning._tour_reference` imports `dicpp.geometry._segment_reference`).

Examples
--------
>>> from dicpp.geometry._segment_kernels import segment_free
>>> d = kernel_cache_dir()
>>> d.name == "numba-" + sources_digest()
True
>>> segment_free._cache._cache_path.startswith(str(d))   # where numba keeps it
True
"""

from __future__ import annotations

import hashlib
import logging
import os
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numba
from numba.core import event as _event
from numba.misc.appdirs import AppDirs

__all__ = [
    "PACKAGE_DIR",
    "Compiles",
    "compiles",
    "kernel",
    "kernel_cache_dir",
    "kernel_sources",
    "reporting_compiles",
    "sources_digest",
]

logger = logging.getLogger(__name__)

#: The package whose kernel sources key the cache (the ``dicpp`` directory), found from
#: this module's dotted name so that the module may move within the package.
PACKAGE_DIR = Path(__file__).resolve().parents[__name__.count(".") - 1]


def _is_kernel_source(path: Path) -> bool:
    return path.name.startswith("_") and path.name.endswith("kernels.py")


def kernel_sources(package_dir: Path = PACKAGE_DIR) -> list[Path]:
    """Every kernel module under ``package_dir``, sorted by path.

    Examples
    --------
    >>> names = [p.name for p in kernel_sources()]
    >>> "_segment_kernels.py" in names and "_theta_kernels.py" in names
    True
    """
    package_dir = Path(package_dir)
    found = (p for p in package_dir.rglob("*.py") if "__pycache__" not in p.parts)
    return sorted(p for p in found if _is_kernel_source(p))


def sources_digest(package_dir: Path = PACKAGE_DIR) -> str:
    """16 hex digits of SHA-256 over the kernel sources of ``package_dir`` and this file.

    Each file contributes its path relative to ``package_dir`` and its bytes, so a
    renamed, added, removed or edited kernel module changes the digest.
    """
    package_dir = Path(package_dir)
    h = hashlib.sha256()
    for path in kernel_sources(package_dir):
        h.update(path.relative_to(package_dir).as_posix().encode() + b"\0")
        h.update(path.read_bytes() + b"\0")
    h.update(Path(__file__).read_bytes())
    return h.hexdigest()[:16]


def _writable(directory: Path) -> bool:
    try:
        directory.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=directory).close()
    except OSError:
        return False
    return True


def kernel_cache_dir(package_dir: Path = PACKAGE_DIR, base: Path | None = None) -> Path:
    """Directory of the compiled kernels: ``<base>/numba-<sources_digest(package_dir)>``.

    ``base`` defaults to ``NUMBA_CACHE_DIR`` when the user set it, else the package's
    ``__pycache__`` (or numba's user cache directory when that is not writable, as in
    a read-only install).
    """
    if base is None:
        base = Path(numba.config.CACHE_DIR or Path(package_dir) / "__pycache__")
        if not numba.config.CACHE_DIR and not _writable(base):
            base = Path(AppDirs(appname="numba", appauthor=False).user_cache_dir) / "dicpp"
    return Path(base) / f"numba-{sources_digest(package_dir)}"


_CACHE_DIR = kernel_cache_dir()

#: The attribute `kernel` sets on a dispatcher: the cache directory it compiles into.
_DIR_ATTR = "_dicpp_cache_dir"
# Seconds between two lines while compiles follow one another.
_PROGRESS_EVERY = 5.0


@dataclass(frozen=True)
class Compiles:
    """Kernels compiled (not loaded from the cache) into one directory by this process.

    Attributes
    ----------
    count : int
        Kernels compiled, a kernel called from another counted in the caller's compile.
    seconds : float
        Their compile time.
    """

    count: int = 0
    seconds: float = 0.0


class _CompileLog(_event.Listener):
    """Counts and logs numba's ``numba:compile`` events of the kernels of `kernel`.

    numba fires the event only after the kernel's cache had no machine code for the
    argument types. Compiles run under numba's global compiler lock, one at a time,
    so a plain depth counter finds the outermost kernel of nested compiles.
    """

    def __init__(self) -> None:
        self.depth = 0
        self.t0 = 0.0
        self.last_line = 0.0
        self.done: dict[str, Compiles] = {}

    def on_start(self, event) -> None:
        where = getattr(event.data["dispatcher"], _DIR_ATTR, None)
        if where is None:
            return
        self.depth += 1
        if self.depth > 1:
            return
        self.t0 = time.perf_counter()
        if where not in self.done:  # the first compile into ``where`` in this process
            self.done[where] = Compiles()
            self.last_line = self.t0
            name = event.data["dispatcher"].py_func.__qualname__
            if any(Path(where).rglob("*.nbi")):  # numba's index files: a cache in use
                logger.info("compiling numba kernel %s for new argument types into %s",
                            name, where)
            else:
                logger.info("compiling the numba kernels once into %s (later runs load "
                            "them from there)", where)

    def on_end(self, event) -> None:
        where = getattr(event.data["dispatcher"], _DIR_ATTR, None)
        if where is None:
            return
        self.depth -= 1
        if self.depth:
            return
        now = time.perf_counter()
        was = self.done[where]
        done = self.done[where] = Compiles(was.count + 1, was.seconds + now - self.t0)
        if now - self.last_line >= _PROGRESS_EVERY:
            self.last_line = now
            logger.info("numba kernels compiled so far: %d in %.0f s", done.count, done.seconds)


_COMPILE_LOG = _CompileLog()
_event.register("numba:compile", _COMPILE_LOG)


def compiles(cache_dir: Path | None = None) -> Compiles:
    """The kernels this process compiled into ``cache_dir`` (default `kernel_cache_dir`).

    Examples
    --------
    >>> compiles(Path("/nonexistent"))
    Compiles(count=0, seconds=0.0)
    """
    return _COMPILE_LOG.done.get(os.fspath(cache_dir or _CACHE_DIR), Compiles())


@contextmanager
def reporting_compiles(cache_dir: Path | None = None) -> Iterator[None]:
    """Log at INFO, after the block, how many kernels it compiled and how long it took.

    Wrap what loads every kernel (a warm-up); a block that only loads cached kernels
    logs nothing.

    Examples
    --------
    >>> with reporting_compiles():
    ...     pass
    """
    before = compiles(cache_dir)
    yield
    after = compiles(cache_dir)
    n = after.count - before.count
    if n:
        logger.info("compiled %d numba kernels in %.0f s into %s", n,
                    after.seconds - before.seconds, os.fspath(cache_dir or _CACHE_DIR))


def kernel(func=None, /, *, cache_dir: Path | None = None, **options):
    """``numba.njit(cache=True, **options)`` with the cache in `kernel_cache_dir`.

    numba reads ``numba.config.CACHE_DIR`` once, when it decorates a function
    (`numba.core.caching.UserProvidedCacheLocator`); it is set for that moment only,
    so other numba code in the process keeps its own cache. Use as ``@kernel`` or
    ``@kernel(parallel=True)``; ``cache_dir`` overrides the directory (for tests). A
    compile (a cache miss) is logged (module docstring).
    """

    def decorate(f):
        saved = numba.config.CACHE_DIR
        where = os.fspath(cache_dir or _CACHE_DIR)
        numba.config.CACHE_DIR = where
        try:
            dispatcher = numba.njit(cache=True, **options)(f)
        finally:
            numba.config.CACHE_DIR = saved
        setattr(dispatcher, _DIR_ATTR, where)  # what `_CompileLog` reports on
        return dispatcher

    return decorate if func is None else decorate(func)

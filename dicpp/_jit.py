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
import os
import tempfile
from pathlib import Path

import numba
from numba.misc.appdirs import AppDirs

__all__ = ["PACKAGE_DIR", "kernel", "kernel_cache_dir", "kernel_sources", "sources_digest"]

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


def kernel(func=None, /, *, cache_dir: Path | None = None, **options):
    """``numba.njit(cache=True, **options)`` with the cache in `kernel_cache_dir`.

    numba reads ``numba.config.CACHE_DIR`` once, when it decorates a function
    (`numba.core.caching.UserProvidedCacheLocator`); it is set for that moment only,
    so other numba code in the process keeps its own cache. Use as ``@kernel`` or
    ``@kernel(parallel=True)``; ``cache_dir`` overrides the directory (for tests).
    """

    def decorate(f):
        saved = numba.config.CACHE_DIR
        numba.config.CACHE_DIR = os.fspath(cache_dir or _CACHE_DIR)
        try:
            return numba.njit(cache=True, **options)(f)
        finally:
            numba.config.CACHE_DIR = saved

    return decorate if func is None else decorate(func)

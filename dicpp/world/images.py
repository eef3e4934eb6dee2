"""Decoding the PNG images of a map folder: level images and zone label images.

Level images may be 8-bit grey, grey+alpha, RGB, RGBA, palette or 1-bit PNGs. A pixel
is an obstacle when its luminance (ITU-R 601-2 luma, as Pillow's ``convert("L")``
computes it; alpha is ignored) is below 128, i.e. the threshold is at 50 %. In a
label image the label of a pixel is its grey value, or its index for a palette image.
Row 0 of an array is the top row of the image.

Examples
--------
>>> import tempfile, pathlib
>>> p = pathlib.Path(tempfile.mkdtemp()) / "h0.png"
>>> Image.fromarray(np.array([[0, 255]], np.uint8)).save(p)
>>> read_level_image(p).tolist()
[[True, False]]
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image, UnidentifiedImageError

from dicpp.errors import MapFormatError

__all__ = ["read_label_image", "read_level_image"]

# Image modes read as 8-bit luminance; 16-bit and float images are refused rather
# than guessed at, since their "50 %" depends on a range the file does not state.
_LEVEL_MODES = ("1", "L", "LA", "P", "PA", "RGB", "RGBA")
_LABEL_MODES = ("1", "L", "P")


def _read_image(path: Path, modes: tuple[str, ...], what: str) -> Image.Image:
    """The image at ``path``, fully read, if its mode is one of ``modes``."""
    try:
        with Image.open(path) as im:
            im.load()
    except FileNotFoundError:
        raise MapFormatError(f"{path}: {what} image not found") from None
    except (UnidentifiedImageError, OSError, ValueError) as e:
        first = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise MapFormatError(f"{path}: cannot read the {what} image ({first})") from None
    if im.mode not in modes:
        raise MapFormatError(
            f"{path}: unsupported image mode {im.mode!r} for a {what} image "
            f"(expected one of {', '.join(modes)})"
        )
    return im


def read_level_image(path: Path | str) -> np.ndarray:
    """(R, C) bool occupancy of one level image: luminance < 128 is an obstacle.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "h0.png"
    >>> Image.fromarray(np.array([[0, 127, 128, 255]], np.uint8)).save(p)
    >>> read_level_image(p).tolist()
    [[True, True, False, False]]
    """
    path = Path(path)
    im = _read_image(path, _LEVEL_MODES, "level")
    return np.asarray(im.convert("L")) < 128


def read_label_image(path: Path | str) -> np.ndarray:
    """(R, C) int labels of a zone label image: grey value, or palette index.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "zones.png"
    >>> Image.fromarray(np.array([[0, 7]], np.uint8)).save(p)
    >>> read_label_image(p).tolist()
    [[0, 7]]
    """
    path = Path(path)
    im = _read_image(path, _LABEL_MODES, "zone label")
    if im.mode == "1":
        im = im.convert("L")
    return np.asarray(im).astype(np.int64)

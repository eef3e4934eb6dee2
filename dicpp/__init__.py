"""dicpp: divide-et-impera coverage path planning for a UAV with a conic camera.

The library is pure: no configuration framework, no printing. See the README for
the command-line entry points.
"""

from dicpp.errors import DicppError

__version__ = "0.1.0"

__all__ = ["DicppError", "__version__"]

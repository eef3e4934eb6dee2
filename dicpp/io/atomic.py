"""Atomic file writes (public name); the code lives in `dicpp._atomic`.

It sits outside `dicpp.io` so that `dicpp.world` can use it too: importing
`dicpp.io` pulls in the waypoint writer, which imports `dicpp.world`.
"""

from dicpp._atomic import TEMP_SUFFIX, atomic_file, is_temp, write_bytes_atomic, write_text_atomic

__all__ = ["TEMP_SUFFIX", "atomic_file", "write_text_atomic", "write_bytes_atomic", "is_temp"]

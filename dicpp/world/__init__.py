"""Environment model, loaders, built-in maps and validation.

Examples
--------
>>> from dicpp.world import Environment
>>> import numpy as np
>>> Environment(np.zeros((2, 3, 3), bool), [0, 2]).shape
(3, 3)
"""

from dicpp.world.builtin import BUILTIN_NAMES, load_builtin
from dicpp.world.environment import Division, Environment, Zone, overhang_columns, slab_bounds
from dicpp.world.mapfolder import (
    downsample,
    downsample_labels,
    environment_equal,
    load,
    read_label_image,
    read_level_image,
    save,
    save_npz,
)
from dicpp.world.validate import unreachable_voxels, unseen_ground_cells, validate

__all__ = [
    "BUILTIN_NAMES",
    "Division",
    "Environment",
    "Zone",
    "downsample",
    "downsample_labels",
    "environment_equal",
    "load",
    "load_builtin",
    "overhang_columns",
    "read_label_image",
    "read_level_image",
    "save",
    "save_npz",
    "slab_bounds",
    "unreachable_voxels",
    "unseen_ground_cells",
    "validate",
]

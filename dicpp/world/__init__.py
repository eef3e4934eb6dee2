"""Environment model, loaders, built-in maps and validation.

Modules, from the model up:

* `environment` - `Environment`, `Division`, `Zone` (the conventions of the model);
  `validate_map` - the geometric checks a map must pass;
* `downsampling` - block votes over grids and label images (thesis section 5.1);
  `images` - decoding level and label PNGs; `compare` - equality and differences;
* `npz` - exact voxel arrays; `mapfolder` - `load` (folders and ``.npz``) and `save`,
  with the ``map.yaml`` fields checked in the private `_fields` and the last steps
  both loaders share in the private `_loading`;
* `description` and `buildings` - readable building descriptions and their voxel
  rule; `builtin` - the thesis's maps A, B and C; `family` - the generated evidence
  family F00..F29 and `load_named`, the loader of every map a job names;
  `generate` - generated cities and tiled maps; `figure` - drawing the levels.

Examples
--------
>>> from dicpp.world import Environment
>>> import numpy as np
>>> Environment(np.zeros((2, 3, 3), bool), [0, 2]).shape
(3, 3)
"""

from dicpp.world.builtin import BUILTIN_NAMES, load_builtin
from dicpp.world.compare import environment_equal
from dicpp.world.downsampling import downsample, downsample_labels
from dicpp.world.environment import Division, Environment, Zone, overhang_columns, slab_bounds
from dicpp.world.family import NAMED_MAPS, load_named
from dicpp.world.images import read_label_image, read_level_image
from dicpp.world.mapfolder import load, save
from dicpp.world.npz import save_npz
from dicpp.world.validate import roofed_ground_cells, unreachable_voxels, validate_map

__all__ = [
    "BUILTIN_NAMES",
    "NAMED_MAPS",
    "Division",
    "Environment",
    "Zone",
    "downsample",
    "downsample_labels",
    "environment_equal",
    "load",
    "load_builtin",
    "load_named",
    "overhang_columns",
    "read_label_image",
    "read_level_image",
    "roofed_ground_cells",
    "save",
    "save_npz",
    "slab_bounds",
    "unreachable_voxels",
    "validate_map",
]

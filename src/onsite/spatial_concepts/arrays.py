"""The learner's array types, and the layout of a particle's concept and region rows."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
Index = NDArray[np.intp]

HEAD = 4  # concept row: n_c, word total, object total, feature total, then the counts
REGION = 7  # region row: n_k, sum x (2), sum x x^T (4)

"""lookreach: neural-dynamic robot control that learns to look, then learns to reach.

The distribution's own package holds what every part shares: the plain-data interfaces between brain and body
(:mod:`lookreach.interfaces`) and the command-line front end (:mod:`lookreach.cli`).
"""

import os

__version__ = "0.1.0"

# The brain's and the body's matrix products are small: BLAS worker threads only add hand-over costs and, on a busy
# machine, contend with the other process (a looking step: 9.2 ms with OpenBLAS' default threads beside a busy
# process, 1.7 ms with one). Set before numpy loads; the environment still wins if it says otherwise.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

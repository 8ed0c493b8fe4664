"""mfcbench: generic multirotor models and model-free control benchmarks.

Implements Bouzid, Siguerdidjane and Bestaoui, "Generic dynamic modeling for multirotor VTOL
UAVs and robust sliding mode based model-free control for 3D navigation", ICUAS 2018.
"""

import os as _os

# The linear algebra here is of matrices of at most 8 x 8 (mixers, margins, Dryden filters):
# BLAS threads only spin (scipy's expm with OpenBLAS threads doubled the CPU time of ADRC
# runs) and would multiply with the runner's own threads and processes. One BLAS thread,
# unless the user chose otherwise; it must be set before numpy is first imported.
for _var in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    _os.environ.setdefault(_var, "1")

from .airframe import Airframe, AllocationError, Mixer, Rotor, make_airframe  # noqa: E402
from .dynamics import Effects, Plant, Trajectory, initial_state, simulate  # noqa: E402
from .dynamics.batch_run import BatchTrajectory, simulate_batch  # noqa: E402

__version__ = "0.1.0"

__all__ = [
    "Airframe",
    "AllocationError",
    "BatchTrajectory",
    "Effects",
    "Mixer",
    "Plant",
    "Rotor",
    "Trajectory",
    "__version__",
    "initial_state",
    "make_airframe",
    "simulate",
    "simulate_batch",
]

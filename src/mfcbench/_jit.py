"""One place that decides how kernels are compiled.

Every kernel is a numba ``njit`` function over plain float64 arrays, cached on disk
(``cache=True``). Set ``NUMBA_DISABLE_JIT=1`` to run the very same code as pure Python, for
debugging with pdb or print (tests compare both paths to 1e-12).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

import numba

F = TypeVar("F", bound=Callable[..., Any])


def kernel(func: F) -> F:
    """Compile ``func`` in nopython mode with the numpy error model (no zero-division checks)."""
    return numba.njit(cache=True, error_model="numpy", nogil=True)(func)  # type: ignore[return-value]

"""The ``mfcbench`` program object: the typer app that keeps Python's cyclic garbage collector
off what start-up creates, and the call that turns it on once a command has loaded what it
needs. A concept of its own because it is about the process (start-up and exit time), not
about any command."""

from __future__ import annotations

import gc
from typing import Any

import typer


class Program(typer.Typer):
    """The ``mfcbench`` program (the console script, ``python -m mfcbench``): the typer app,
    with Python's cyclic garbage collector kept off the objects that start-up creates.

    A run's imports (numba, scipy, pydantic and the scenario models) and numba's loading of
    the kernels leave about 150,000 long-lived container objects that hold no garbage.
    Collecting while they are created traverses them again and again, and the interpreter's
    collections at exit traverse them all several times more (0.25-0.3 s of CPU alone):
    about 0.4 s of the warm six-controller study's CPU in all. So start-up runs with the
    collector off; :func:`startup_done` (once the command has imported and loaded what it needs)
    moves what exists to the permanent generation (``gc.freeze``) and turns collection on for
    the work itself; and at exit everything is frozen, so that the final collections are
    short (memory is still freed by reference counting, and nothing is left unclosed: results
    are written by context managers). Tests call the app through typer's CliRunner, which
    does not come here: their collector is untouched."""

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        global _AS_PROGRAM
        _AS_PROGRAM = True
        gc.disable()
        try:
            return super().__call__(*args, **kwargs)
        finally:
            gc.freeze()


_AS_PROGRAM = False


def startup_done() -> None:
    """The command has imported what it needs: collect garbage from now on, never through
    what start-up created (see :class:`Program`)."""
    if _AS_PROGRAM and not gc.isenabled():
        gc.freeze()
        gc.enable()

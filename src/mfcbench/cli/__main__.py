"""`python -m mfcbench.cli` runs the command line (as the console script and `python -m
mfcbench` do)."""

from . import app

if __name__ == "__main__":
    app()

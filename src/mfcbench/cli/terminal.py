"""Where the commands write: the rich console of their tables and the one-line error that ends
a command with a non-zero exit and no traceback (the project's rule for bad input)."""

from __future__ import annotations

import typer
from rich.console import Console

console = Console()


def fail(message: str, code: int = 2) -> typer.Exit:
    """Print a one-line error and return the Exit to raise (no traceback)."""
    typer.echo(f"error: {message}", err=True)
    return typer.Exit(code)

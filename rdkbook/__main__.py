"""``python -m rdkbook`` runs the command-line interface."""

from .cli import run

run()

"""``python -m bevel_taichi`` runs the CLI."""

from .cli import console

console()

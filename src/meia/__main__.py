"""``python -m meia`` runs the command line."""

from meia.cli import run

run()

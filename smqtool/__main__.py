"""``python -m smqtool`` runs the command-line interface."""

from smqtool.cli import main

main()

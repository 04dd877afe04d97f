"""Subcommands of the ``monolayer`` CLI, one module each (see :mod:`monolayer.cli`)."""

"""Subcommands of the ``telecrane`` command line (see :mod:`telecrane.cli`)."""

"""The telecrane test suite (a package, so helpers import as ``tests.<folder>.<module>``)."""

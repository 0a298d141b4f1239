"""Tests of the controllers: NumPy and compiled paths, limits, registry."""

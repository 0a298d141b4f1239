"""Tests of the fractional operators, methods, streams and the fractional ODE solver."""

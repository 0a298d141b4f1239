"""Tests of the crane model: parameters, dynamics, kernels, drawing, SymPy cross-check."""

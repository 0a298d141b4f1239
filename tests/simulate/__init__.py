"""Tests of the simulation drivers: engines, closed loop, loop cache, command line."""

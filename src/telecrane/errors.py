"""Exceptions shared by every module of telecrane.

Each subclasses a builtin so callers can catch the usual type; each message says what was
expected, what came, and how to fix it.
"""

from __future__ import annotations


class ConfigError(ValueError):
    """A parameter, scenario or command-line value is invalid (wrong type, range or key)."""


class ModelError(ValueError):
    """A state or input given to the crane model is invalid (NaN, wrong shape, s <= 0)."""

"""Tests of ``telecrane explore``: settings, command line, browser."""

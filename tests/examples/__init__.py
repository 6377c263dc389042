"""Tests of the single-file examples under examples/: their own functions and short runs of their command lines."""

"""Tests of experiments: the commands, the analysis and the recorded results."""

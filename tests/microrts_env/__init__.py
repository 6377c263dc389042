"""Tests of microrts_env: the engine against the Java traces, the envs, the trace recorder."""

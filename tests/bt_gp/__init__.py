"""Tests of bt_gp: trees, the gate, both evaluation paths, evolution runs and their backends."""

"""Tests of src/panda_sim/experiments/ (the in-process runner, sweeps, metrics and reports)."""

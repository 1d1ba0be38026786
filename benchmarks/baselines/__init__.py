"""Baselines: how a reader of the paper would write the VS-Joint controller and simulation."""

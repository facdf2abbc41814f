"""Tests of fsapio.envs (the learning environments) and of Simulation state snapshots."""

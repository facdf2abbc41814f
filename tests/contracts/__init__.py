"""Contracts across the whole package: input checking at the boundary, error types,
invariants (permutation, translation, rotation) and determinism."""

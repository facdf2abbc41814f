"""Unit tests: one file per public module of fsapio."""

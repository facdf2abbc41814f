"""Placeholder so that ``fsapio.cli.sweep`` imports on the sweep branch; the command
line's real entry point (issue 5) replaces this file."""

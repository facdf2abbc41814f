"""The command line (fsapio.cli)."""

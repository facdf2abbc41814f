"""Figures and animations (fsapio.figures)."""

"""Robots the trained networks drive: the built-in simulator (and, later, real ones)."""

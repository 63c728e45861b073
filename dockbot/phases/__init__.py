"""One training program a phase: vision, where, rl."""

"""Moves between shapes: their physical limits and the demands that make them (thesis 8.2)."""

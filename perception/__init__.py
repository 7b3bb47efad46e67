"""Perception: point clouds -> roof contours -> map match -> landing-zone verdict (thesis ch. 4)."""

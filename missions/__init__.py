"""Missions: mission items, builders from plans, file formats, procedures."""

"""Procedures that fly a vehicle through a mission: the perch-and-stare state machine."""

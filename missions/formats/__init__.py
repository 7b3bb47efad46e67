"""Mission files: QGroundControl .plan, QGC WPL 110 .waypoints, KML and GeoJSON export."""

from missions.formats.files import read_mission_file, write_mission_file

__all__ = ["read_mission_file", "write_mission_file"]

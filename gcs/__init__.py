"""GCS: the top floor — MAVLink link and protocols, vehicle facade, simulator, TUI, CLI."""

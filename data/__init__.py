"""Vantage's bundled data (maps, LiDAR, procedures, scenarios), installed as the package
``vantage_data`` (``setup.py``) and read through ``importlib.resources`` (``gcs.defaults``).
``SOURCES.md`` says where each file came from and under which licence."""

"""Planning: the ground floor of Vantage.

Geo frames, the city model loaded from OpenStreetMap, visibility, and the planners
(coverage, thesis chapter 2; perch selection, thesis chapter 3). Nothing here imports
``perception``, ``missions`` or ``gcs``.
"""

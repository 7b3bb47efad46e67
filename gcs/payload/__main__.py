"""``python -m gcs.payload``: see ``gcs.payload.node``."""

import sys

from gcs.payload.node import main

sys.exit(main())

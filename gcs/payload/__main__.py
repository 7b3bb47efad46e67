"""``python -m gcs.payload``: see ``gcs.payload.node``."""

import sys

from gcs.payload.node import main

if __name__ == "__main__":
    sys.exit(main())

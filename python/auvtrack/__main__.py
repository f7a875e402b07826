"""``python -m auvtrack``: the same command line as the ``auvtrack`` script (:mod:`auvtrack.cli`)."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())

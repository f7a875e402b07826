"""``python -m auvtrack``: the command line of the ``auvtrack`` script (:mod:`auvtrack.cli`)."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())

"""``python -m gloam``: the command line (as the ``gloam`` script)."""

import sys

from .cli import main

sys.exit(main())

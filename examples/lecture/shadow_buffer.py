"""The lecture companion's page "shadow-buffer" (gloam.lecture): prints the numbers its
slides work out and renders its pictures side by side.

    python examples/lecture/shadow_buffer.py [-o DIR]
"""

import sys

from gloam.cli import main

if __name__ == "__main__":
    args = sys.argv[1:] or ["-o", "lecture"]
    sys.exit(main(["lecture", "shadow-buffer", *args]))

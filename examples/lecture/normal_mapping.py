"""The lecture companion's page "normal-mapping" (gloam.lecture): prints the numbers its
slides work out and renders its pictures side by side.

    python examples/lecture/normal_mapping.py [-o DIR]
"""

import sys

from gloam.cli import main

if __name__ == "__main__":
    args = sys.argv[1:] or ["-o", "lecture"]
    sys.exit(main(["lecture", "normal-mapping", *args]))

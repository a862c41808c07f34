"""python3 -m camproj: the version, the backends and the devices (what `camproj info` prints)."""
import sys

from . import info_text

if __name__ == "__main__":
    sys.stdout.write(info_text())

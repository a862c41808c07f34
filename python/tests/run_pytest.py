"""Runs the Python suite with pytest, or reports a skip (exit 77) when pytest, numpy or
cv2 is missing for this interpreter (Debian: python3-pytest, python3-numpy,
python3-opencv, for /usr/bin/python3)."""
import sys


def main():
    missing = []
    for name in ("pytest", "numpy", "cv2"):
        try:
            __import__(name)
        except ImportError:
            missing.append(name)
    if missing:
        print(f"camproj python tests skipped: {sys.executable} cannot import {', '.join(missing)}")
        sys.exit(77)
    import pytest

    sys.exit(pytest.main(["-q", "-p", "no:cacheprovider", sys.argv[1]] + sys.argv[2:]))


# The Dask suite's worker processes are spawned: they import this module again, and must
# not run the suite.
if __name__ == "__main__":
    main()

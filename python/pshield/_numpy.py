"""numpy, imported when first used: `import pshield` works without it (the
scenario loader, certify and check_certificate need none); arrays, the
shield and the environment do."""

import importlib
import sys


def require():
    """numpy, or an ImportError that says what needs it and where it comes from."""
    try:
        return importlib.import_module("numpy")
    except ImportError as e:
        raise ImportError("pshield's arrays, shield and environment need numpy (Debian: python3-numpy)") from e


class LazyNumpy:
    def __init__(self, namespace):
        self._namespace = namespace

    def __getattr__(self, name):
        numpy = require()
        self._namespace["np"] = numpy  # later uses in that module see numpy itself
        return getattr(numpy, name)


def is_integer(v):
    """An int or a numpy integer, not a bool (without importing numpy)."""
    if isinstance(v, bool):
        return False
    if isinstance(v, int):
        return True
    numpy = sys.modules.get("numpy")
    return numpy is not None and isinstance(v, numpy.integer)

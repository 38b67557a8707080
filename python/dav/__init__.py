"""Dav in software: developmental learning and the Dav humanoid platform.

The learning core lives in :mod:`dav.learn` (IHDR, CCIPCA, amnesic averages); experiments
that re-run the dissertation's figures live in :mod:`dav.experiments` and behind the ``dav``
command line.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("dav")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0"

__all__ = ["__version__"]

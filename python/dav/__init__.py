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


def _register_environments() -> None:
    """``gym.make("dav/Navigate-v0")`` after ``import dav``; the environment's module is only
    imported when one is made."""
    try:
        import gymnasium
    except ImportError:  # pragma: no cover - gymnasium is a dependency
        return
    if "dav/Navigate-v0" not in gymnasium.registry:
        gymnasium.register(id="dav/Navigate-v0", entry_point="dav.nav.env:NavigateEnv")


_register_environments()

"""The body: models of Dav's mechanics (thesis chapter 2).

:func:`chain` gives a kinematic chain by name (D-H tables 2.2-2.4, whole-body chains from the
base); :func:`joints` the 43 degrees of freedom; :mod:`dav.body.base` the caster base.
"""

from dav.body.chain import Chain, Link
from dav.body.model import Joint, chain, chains, joints

__all__ = ["Chain", "Joint", "Link", "chain", "chains", "joints"]

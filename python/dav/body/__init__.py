"""The body: models of Dav's mechanics (thesis chapter 2).

:func:`chain` gives a kinematic chain by name (D-H tables 2.2-2.4, whole-body chains from the
base), :func:`dynamics` its Lagrange-Euler model; :func:`joints` the degrees of freedom;
:mod:`dav.body.base` the caster base.
"""

from dav.body.chain import Chain, Link
from dav.body.dynamics import Dynamics, LinkInertia
from dav.body.model import Joint, chain, chains, dynamics, joints

__all__ = [
    "Chain",
    "Dynamics",
    "Joint",
    "Link",
    "LinkInertia",
    "chain",
    "chains",
    "dynamics",
    "joints",
]

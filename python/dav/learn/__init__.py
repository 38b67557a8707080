"""The learning core: a general incremental-learning library that knows nothing of robots.

* :class:`Amnesic`, :class:`AmnesicStats`: amnesic averages (thesis eqs. 3.11-3.13).
* :class:`CCIPCA`: candid covariance-free incremental PCA (thesis 3.5.2).
* :class:`IHDRRegressor`: incremental hierarchical discriminant regression (thesis 3.5.3,
  appendix A), with :class:`PrimedContext` for the primed contexts it retrieves.

The developmental architecture of chapter 3, one part a module: :mod:`.value` (the innate
value system, 3.5.5), :mod:`.sensory` (sensory mapping and attention, 3.5.1, 3.3.2),
:mod:`.motor` (gating, subsumption, primitives, 3.5.4), :mod:`.priming` (the priming mapping F,
3.4.3), :mod:`.sensorimotor` (the cycle of 3.5.6) and :mod:`.architecture` (types 1-6, 3.3).
"""

from dav.learn.amnesic import Amnesic, AmnesicStats
from dav.learn.ccipca import CCIPCA
from dav.learn.ihdr import IHDRRegressor, PrimedContext

__all__ = ["Amnesic", "AmnesicStats", "CCIPCA", "IHDRRegressor", "PrimedContext"]

"""The learning core: a general incremental-learning library that knows nothing of robots.

* :class:`Amnesic`, :class:`AmnesicStats`: amnesic averages (thesis eqs. 3.11-3.13).
* :class:`CCIPCA`: candid covariance-free incremental PCA (thesis 3.5.2).
* :class:`IHDRRegressor`: incremental hierarchical discriminant regression (thesis 3.5.3,
  appendix A), with :class:`PrimedContext` for the primed contexts it retrieves.
"""

from dav.learn.amnesic import Amnesic, AmnesicStats
from dav.learn.ccipca import CCIPCA
from dav.learn.ihdr import IHDRRegressor, PrimedContext

__all__ = ["Amnesic", "AmnesicStats", "CCIPCA", "IHDRRegressor", "PrimedContext"]

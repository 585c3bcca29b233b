"""Former name of `dgpsolver.search`, kept so that existing scripts run: the same public names.

    >>> from dgpsolver import realsearch as rs      # as before; new code: from dgpsolver import search

Only the names are shared: to replace a function for a test (monkeypatch), patch it in the
module of dgpsolver.search that calls it.
"""

from .search import *  # noqa: F403
from .search import __all__  # noqa: F401

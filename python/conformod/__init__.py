"""Conformal modules (complete conformal invariants) of genus-0 triangle meshes with boundary, with rigorous
brackets, and the shape layer on top: descriptors, distances, equivalence verdicts and the SQLite shape index.

The compiled part is ``conformod._conformod``; everything it defines is re-exported here. Distributed indexing
on a Dask cluster lives in ``conformod.dask`` (import it explicitly; it needs python3-distributed).
"""
from ._conformod import *  # noqa: F401,F403
from ._conformod import __doc__ as _compiled_doc, __version__  # noqa: F401
from .results import *  # noqa: F401,F403  (typed results: ModuleResult, Interval, ...)

__doc__ = (__doc__ or "") + "\n" + (_compiled_doc or "")

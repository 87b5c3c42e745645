"""The paper's fuzzy systems, as ``frta.fuzzy.Engine`` (exact centroid, as in the paper)."""

from .. import _native
from .._native import Engine

__all__ = ["frta", "table_d", "fia"]


def frta() -> Engine:
    """The FRTA capability system (spec §3, Table 2 and its rules)."""
    return _native.preset_frta()


def table_d() -> Engine:
    """The FRTA system with Table D's output terms (spec §10 Q2)."""
    return _native.preset_table_d()


def fia() -> Engine:
    """FIA's priority system (spec §6.5)."""
    return _native.preset_fia()

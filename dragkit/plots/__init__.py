"""Figures: plotting only, from tidy tables written by the computing side (see ``_base``)."""

from ._base import read_csv_table, write_csv_table
from .exponents import plot_drag_exponents

__all__ = ["plot_drag_exponents", "read_csv_table", "write_csv_table"]

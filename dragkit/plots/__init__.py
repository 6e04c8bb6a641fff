"""Figures: plotting only, from tidy tables written by the computing side (see ``_base``)."""

from ._base import read_csv_table, write_csv_table
from .exponents import plot_drag_exponents
from .rebound import figure_rebound, plot_runs

__all__ = ["figure_rebound", "plot_drag_exponents", "plot_runs", "read_csv_table",
           "write_csv_table"]

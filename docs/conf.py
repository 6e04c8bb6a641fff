"""Sphinx configuration of the dragkit documentation.

Build: ``pip install -e ".[docs]" && sphinx-build -W -b html docs docs/_build/html``.
``DRAGKIT_DOCS_FAST=1`` runs the gallery at its fast settings (the full-model example reads
its stored result instead of running); ``DRAGKIT_DOCS_GALLERY=0`` skips running it.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(DOCS / "_ext"))

import dragkit  # noqa: E402

project = "dragkit"
author = "the dragkit authors"
copyright = "the dragkit authors"  # noqa: A001 - Sphinx's name
release = dragkit.__version__
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx_click",
    "sphinx_gallery.gen_gallery",
    "dragkit_results",  # docs/_ext: the verification and performance pages from results files
    "dragkit_api",  # docs/_ext: the API page from dragkit._EXPORTS
    "dragkit_plain_text",  # docs/_ext: plain-text |x| in docstrings and help is not rST
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store", "auto_examples/*.ipynb",
                    "auto_examples/*.py", "auto_examples/*.zip", "auto_examples/*.md5",
                    "auto_examples/*.json"]
root_doc = "index"

myst_enable_extensions = ["dollarmath", "colon_fence", "deflist"]
myst_heading_anchors = 3

# The docstrings are numpydoc-flavoured prose; napoleon reads them without demanding every
# section (numpydoc's validation would fail on the many one-line docstrings).
napoleon_google_docstring = False
napoleon_numpy_docstring = True
autodoc_default_options = {"members": False, "undoc-members": False}
autodoc_typehints = "signature"
autodoc_member_order = "bysource"
autosummary_generate = False

html_theme = "furo"
html_title = f"dragkit {release}"
html_static_path: list[str] = []

# -- the gallery ---------------------------------------------------------------------------
FAST = os.environ.get("DRAGKIT_DOCS_FAST", "0") not in ("", "0")
RUN_GALLERY = os.environ.get("DRAGKIT_DOCS_GALLERY", "1") not in ("", "0")
os.environ.setdefault("MPLBACKEND", "agg")

sphinx_gallery_conf = {
    "examples_dirs": str(ROOT / "examples"),
    "gallery_dirs": str(DOCS / "auto_examples"),
    "filename_pattern": r"/plot_",
    "plot_gallery": RUN_GALLERY,
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "show_memory": False,
    "reset_modules": ("matplotlib",),
    "abort_on_example_error": True,
    "only_warn_on_example_error": False,
}

# -- results pages (docs/_ext/dragkit_results.py) -------------------------------------------
dragkit_results_dirs = [ROOT / "benchmarks" / "results"]
dragkit_results_csv_dirs = [ROOT / "benchmarks" / "results", ROOT / "benchmarks" / "figures"]
dragkit_benchmarks_dir = ROOT / "benchmarks"

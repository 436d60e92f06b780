"""Sphinx configuration of the SimModHeli documentation: the Markdown pages of docs/
(MyST, every docs/*.md picked up by the glob toctree of index.md) and an API reference
from the docstrings (docs/api/index.md). Build, after `pip install .[docs]`:
`sphinx-build -W -b html docs build/docs` (tests/python/test_docs.py runs it)."""

project = "SimModHeli"
author = "SimModHeli developers"
extensions = ["myst_parser", "sphinx.ext.autodoc", "sphinx.ext.napoleon", "sphinx.ext.mathjax"]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
root_doc = "index"
exclude_patterns = ["_build"]
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3
# Links from the pages to source files of the repository (../cpp/..., ../tools/...) are
# not documents of the site: they stay plain links, without a warning.
suppress_warnings = ["myst.xref_missing"]
autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": True}
autodoc_member_order = "bysource"
autodoc_typehints = "description"
napoleon_numpy_docstring = True
napoleon_google_docstring = False
napoleon_use_ivar = True
html_theme = "alabaster"
nitpicky = False

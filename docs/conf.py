"""Sphinx configuration of afford's documentation site (``./setup.sh docs`` builds it into
build/docs/html; docs/README.md says why Sphinx, myst and furo)."""

from __future__ import annotations

import afford

project = "afford"
author = "the afford developers"
copyright = "2026, the afford developers"
release = afford.__version__
version = release

extensions = [
    "myst_nb",                 # Markdown pages (myst-parser) and the notebooks, rendered as stored
    "sphinx.ext.autodoc",      # the API reference from the docstrings, the C++ core's bindings included
    "sphinx.ext.napoleon",     # numpydoc-style Parameters / Returns / Raises sections
    "sphinx.ext.mathjax",
]

# The pages: the guide, the reference pages and the notebooks. README.md says how the site is
# made; build/ is where it goes.
exclude_patterns = ["README.md", "_build", "**/.ipynb_checkpoints"]
source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".ipynb": "myst-nb"}

# Links between pages and to headings are checked at build time (warnings are errors in the tests).
myst_heading_anchors = 3
myst_enable_extensions = ["dollarmath", "colon_fence"]
suppress_warnings: list[str] = []

# The notebooks are shown as committed; the tests execute them (tests/python/test_notebooks.py).
nb_execution_mode = "off"

autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": True}
autodoc_typehints = "description"
# Inherited docstrings are Gymnasium's and scikit-learn's, written for their own sites.
autodoc_inherit_docstrings = False
autodoc_member_order = "bysource"
napoleon_numpy_docstring = True
napoleon_google_docstring = False

html_theme = "furo"
html_title = f"afford {release}"
html_static_path: list[str] = []


def _skip(app: object, what: str, name: str, obj: object, skip: bool, options: object) -> bool | None:
    """Leaves out scikit-learn's generated metadata-routing setters (set_fit_request, ...)."""
    if name.startswith("set_") and name.endswith("_request"):
        return True
    return None


def setup(app: object) -> None:
    app.connect("autodoc-skip-member", _skip)  # type: ignore[attr-defined]

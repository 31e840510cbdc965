"""Sphinx configuration of the toolkit's documentation (``scripts/docs.sh`` builds it)."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent / '_ext'))

project = 'tensegrity'
author = 'Tensegrity toolkit maintainers'
copyright = '2026, the tensegrity toolkit maintainers'

extensions = [
    'myst_parser',
    'numpydoc',
    'sphinx.ext.autodoc',
    'sphinx.ext.autosummary',
    'sphinx.ext.mathjax',
    'parameter_reference',
]
source_suffix = {'.md': 'markdown', '.rst': 'restructuredtext'}
exclude_patterns = ['_build', '_ext']
myst_heading_anchors = 3
myst_enable_extensions = ['colon_fence']
autosummary_generate = True
autodoc_default_options = {'members': True, 'undoc-members': False}
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_validation_checks = set()
nitpicky = False
html_theme = 'pydata_sphinx_theme'
html_title = 'tensegrity'
html_theme_options = {'navigation_with_keys': False, 'show_toc_level': 2}
html_static_path = []

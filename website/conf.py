"""Sphinx configuration of the course's website (built by ``make site``, see website/build.py).

The source folder Sphinx reads is the staging folder website/build.py fills: these pages, the
executed lectures (``course/``) and the released exercises (``exercises/``). Notebooks arrive
executed, so myst-nb only renders them. Everything the pages load is served by the site itself:
MathJax is copied into ``_static/mathjax`` from the npm package (no CDN), and no
widget script is loaded (interactive figures show their static image and say how to run them
live).
"""

project = "3D rotation representations for robotics"
author = "The course's authors"
copyright = "the course's authors, MIT licence"

extensions = ["myst_nb", "sphinx.ext.mathjax"]
root_doc = "index"
# notebooks/ holds the released notebooks a learner downloads: files, not pages
exclude_patterns = ["_build", "**.ipynb_checkpoints", "notebooks"]
suppress_warnings: list[str] = []

# MyST: $...$ and $$...$$ as in the notebooks, \begin{...} environments, ::: fences for boxes.
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_dmath_double_inline = True
myst_heading_anchors = 3

# The notebooks are executed by website/build.py (cached by content); never here.
nb_execution_mode = "off"
# No ipywidgets script from a CDN: build.py removes the widget views and keeps the images.
nb_ipywidgets_js: dict = {}
nb_merge_streams = True
# Markdown a cell displays (the tables of lecture 03) is MyST too: tables and $math$.
nb_render_markdown_format = "myst"

# MathJax 3 from the site itself (build.py copies it from build/mathjax, where `make site`
# installs it from the npm registry).
mathjax_path = "mathjax/tex-chtml-full.js"

html_theme = "sphinx_book_theme"
html_title = "3D rotations for robotics"
html_static_path = ["_static"]
html_favicon = "_static/favicon.svg"
html_css_files = ["course.css"]
html_theme_options = {
    "show_toc_level": 2,
    "use_download_button": False,  # exercises carry their own download link
    "home_page_in_toc": True,
    "show_navbar_depth": 1,
}
html_context = {"default_mode": "light"}
html_copy_source = False
html_show_sourcelink = False

"""How a lecture shows its figures: crisp static PNGs, or interactive ones in a live JupyterLab."""

from __future__ import annotations

#: Environment variable forcing :func:`notebook_figures` to ``static`` or ``interactive``.
FIGURES_ENV = "ROTATIONS_FIGURES"


def _live_jupyterlab() -> bool:
    """True when the cell running now was sent by a notebook a person has open in JupyterLab
    (or Notebook 7): their notebook panel sends ``deletedCells`` and ``recordTiming`` with every
    execute request. nbclient (headless execution, CI, nbconvert ``--execute``,
    ``python -m autograder check``) sends neither. (``JPY_SESSION_NAME`` does not tell them
    apart: nbconvert sets it too.)
    """
    try:
        from IPython import get_ipython

        kernel = getattr(get_ipython(), "kernel", None)
        metadata = kernel.get_parent().get("metadata", {}) if kernel is not None else {}
    except Exception:  # no kernel, or an old one without get_parent
        return False
    return "deletedCells" in metadata or "recordTiming" in metadata


def notebook_figures(mode=None) -> str:
    """Choose how a lecture shows its figures; call it in the first cell, after
    ``%matplotlib inline``. Returns the mode chosen, ``"interactive"`` or ``"static"``.

    * ``"interactive"``: ipympl's ``%matplotlib widget``: every figure is a canvas a learner
      can turn (drag a 3D panel) and zoom; an exported notebook still shows each figure as
      a PNG (ipympl stores one with the widget). Chosen by default in a live JupyterLab
      session when ipympl is installed.
    * ``"static"``: inline PNG images at twice the resolution (``retina``), crisp on high-dpi
      screens, each drawn once at its own size (no tight-bbox crop, which draws it twice) and
      encoded for speed; the default everywhere else (nbclient, CI, nbconvert).

    ``mode`` (or the environment variable ``ROTATIONS_FIGURES``) forces one of the two.
    """
    import importlib.util
    import os

    from IPython import get_ipython

    wanted = (mode or os.environ.get(FIGURES_ENV, "")).strip().lower() or None
    if wanted not in (None, "static", "interactive"):
        raise ValueError(
            f"notebook_figures: mode must be 'static' or 'interactive', got {mode!r}"
            f" (or ${FIGURES_ENV}={os.environ.get(FIGURES_ENV)!r})"
        )
    ip = get_ipython()
    if ip is None:
        return "static"
    has_ipympl = importlib.util.find_spec("ipympl") is not None
    if wanted is None:
        wanted = "interactive" if has_ipympl and _live_jupyterlab() else "static"
    if wanted == "interactive" and not has_ipympl:
        raise RuntimeError(
            "notebook_figures: interactive figures need ipympl "
            "(pip install ipympl, it is pinned in constraints.txt)"
        )
    if wanted == "interactive":
        import matplotlib

        ip.run_line_magic("matplotlib", "widget")
        matplotlib.rcParams["figure.max_open_warning"] = 0  # sliders make a figure per move
        # a canvas is shown at its own size (figsize x dpi, and a toolbar beside it): at 90 dpi
        # the widest figures (9.6 in) fit the column with the file browser open
        matplotlib.rcParams["figure.dpi"] = 90
        return "interactive"
    from matplotlib_inline.backend_inline import set_matplotlib_formats

    # the figures are laid out to fit their own canvas (they must, for ipympl): the inline
    # backend's default bbox_inches="tight" would draw every figure twice to crop it. PNG
    # with zlib's run-length strategy (compress_type 3): a figure's flat colours encode faster
    # than with the default strategy, to the same pixels, in a somewhat larger file
    set_matplotlib_formats(
        "retina", bbox_inches=None, pil_kwargs={"compress_level": 6, "compress_type": 3}
    )
    return "static"

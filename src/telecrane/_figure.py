"""The Figure class of :mod:`telecrane.plotting`: a Matplotlib figure that notebooks display.

The plotting helpers build figures without :mod:`matplotlib.pyplot` (no global state, no
display needed). IPython shows such a figure only as ``<Figure size ... with 1 Axes>``: its
``image/png`` printer for ``Figure`` is registered only once pyplot has been imported with an
inline backend. :class:`DisplayFigure` carries its own ``_repr_png_``, so a cell that ends in
``plotting.figure_output_cases(runs, "psi")`` shows the picture in Jupyter whatever the
backend; where IPython's own printer is registered it takes precedence (one image, not two).
"""

from __future__ import annotations

import io

from matplotlib.figure import Figure

__all__ = ["DisplayFigure"]


class DisplayFigure(Figure):
    """A :class:`matplotlib.figure.Figure` with a PNG representation for IPython."""

    #: Resolution of the notebook PNG [dots per inch].
    repr_dpi: float = 100.0

    def _repr_png_(self) -> bytes:
        buf = io.BytesIO()
        self.savefig(buf, format="png", dpi=self.repr_dpi)
        return buf.getvalue()

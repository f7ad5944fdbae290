"""Matplotlib figures without pyplot: every plot in gamellm is drawn on a `Figure` of its own.

No global backend is set and no pyplot state is touched, so gamellm's plots neither depend on
nor change how the program using gamellm draws.
"""

from __future__ import annotations

from typing import Any


def new_figure(width: float, height: float, dpi: float = 100.0) -> Any:
    """A matplotlib `Figure` with its own Agg canvas (write it with `fig.savefig(path)`)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=dpi)
    FigureCanvasAgg(fig)
    return fig

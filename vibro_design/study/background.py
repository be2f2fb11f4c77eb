"""A figure drawn over a background drawn ahead: the same pixels as one whole draw, sooner.

Drawing a study's front figure is most of the time of its last step, and most of that is
the axes: ticks, tick labels, grid lines, labels and titles of seven axes. All of it
depends on the data only through the axes' limits, and those come from the front's
extremes, its anchors, solved first. So, in the figure's process while the study solves
(:func:`draw_ahead`), the figure is drawn at the limits that the anchors' points give it,
without anything drawn at or above the data's zorder, and that picture is kept. When the
whole front has been added (:func:`settle`), the figure's own limits are taken again (as
a figure drawn in one go gets them, by autoscaling); when they are the same, writing the
PNG (:func:`write_png`) draws only what lies at or above the data (the data, the bound
lines, the spines, the legend, the paper's star) over a copy of the picture. Otherwise the
figure is drawn whole, as without this module.

Why the pixels are the same: :meth:`matplotlib.axes.Axes.draw` draws an axes' patch and
then its children in the order of their zorder, and no two axes of the figure overlap.
Drawing the children below :data:`DATA_Z` first and the others after them, in their
order, is the same sequence of operations on the same canvas. The axes' titles (texts,
outside the axes) are drawn with the background; a figure with any other text in an axes
(``Axes.texts``) gets no background. ``tests/test_study_figure.py`` compares the two ways
pixel for pixel and byte for byte.
"""

from __future__ import annotations

import weakref
from operator import attrgetter

#: the zorder of the data (matplotlib's default for lines): what is drawn over the background
DATA_Z = 2.0

#: figure -> (canvas, picture, limits, autoscaling flags, dpi): drawn ahead, not settled
_AHEAD: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
#: figure -> (canvas, picture, dpi): settled, its limits those of the picture
_READY: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def limits(fig) -> list[tuple]:
    """Each axes' (x limits, y limits), autoscaled first where autoscaling is on."""
    return [(tuple(a.get_xlim()), tuple(a.get_ylim())) for a in fig.axes]


def _over(ax) -> list:
    """An axes' children drawn over the background, in their drawing order."""
    titles = {ax.title, *(getattr(ax, n, None) for n in ("_left_title", "_right_title"))}
    kids = [
        ch
        for ch in ax.get_children()
        if ch is not ax.patch and ch.zorder >= DATA_Z and ch not in titles and ch.get_visible()
    ]
    return sorted(kids, key=attrgetter("zorder"))


def _added(fig, add) -> list:
    """Run ``add()`` (which adds artists to ``fig``'s axes); returns the artists it added."""
    before = {id(ch) for a in fig.axes for ch in a.get_children()}
    add()
    return [ch for a in fig.axes for ch in a.get_children() if id(ch) not in before]


def draw_ahead(fig, sample, dpi: float) -> None:
    """Draw ``fig``'s background now: at the limits the artists that ``sample()`` adds give
    it (they are removed again), everything below :data:`DATA_Z`, at ``dpi``.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        A bare figure (no pyplot), its axes laid out, its data not yet added.
    sample : callable
        Adds data that reach the limits the final data is expected to reach.
    dpi : float
        The resolution the figure is written at [dots per inch].
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    if any(a.texts for a in fig.axes):
        return
    auto = [(a.get_autoscalex_on(), a.get_autoscaley_on()) for a in fig.axes]
    lims = _limits_with(fig, sample)
    for a, (x, y) in zip(fig.axes, lims, strict=True):
        a.set_xlim(x)
        a.set_ylim(y)
    canvas = FigureCanvasAgg(fig)
    fig.set_dpi(dpi)
    hidden = [ch for a in fig.axes for ch in _over(a)]
    for ch in hidden:
        ch.set_visible(False)
    try:
        canvas.draw()
    finally:
        for ch in hidden:
            ch.set_visible(True)
    _AHEAD[fig] = (canvas, canvas.copy_from_bbox(fig.bbox), lims, auto, dpi)


def _limits_with(fig, sample) -> list[tuple]:
    """The limits ``fig`` takes with the artists ``sample()`` adds, which are then removed."""
    added = _added(fig, sample)
    try:
        return limits(fig)
    finally:
        for art in added:
            art.remove()
        for a in fig.axes:
            a.relim()


def settle(fig) -> bool:
    """Once the data is added: the figure takes its own limits (its autoscaling as before
    :func:`draw_ahead`); True when they are those of the background, which
    :func:`write_png` then uses."""
    got = _AHEAD.pop(fig, None)
    if got is None:
        return False
    canvas, picture, lims, auto, dpi = got
    for a, (on_x, on_y) in zip(fig.axes, auto, strict=True):
        a.set_autoscalex_on(on_x)
        a.set_autoscaley_on(on_y)
        a.relim()
    for a in fig.axes:
        a.autoscale_view()
    if limits(fig) != lims:
        return False
    _READY[fig] = (canvas, picture, dpi)
    return True


def write_png(fig, path, metadata: dict, dpi: float) -> bool:
    """Write ``fig`` to ``path`` as a PNG drawn over its background (what matplotlib's
    ``savefig`` writes, the same bytes); False, writing nothing, when it has none ready at
    ``dpi``."""
    import matplotlib.image

    got = _READY.pop(fig, None)
    if got is None or got[2] != dpi:
        return False
    canvas, picture, _ = got
    canvas.restore_region(picture)
    renderer = canvas.get_renderer()
    for a in fig.axes:
        for ch in _over(a):
            ch.draw(renderer)
    matplotlib.image.imsave(path, canvas.buffer_rgba(), format="png", origin="upper", dpi=dpi,
                            metadata=metadata)  # fmt: skip
    return True

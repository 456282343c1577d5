"""What every app shares: the :class:`App` base class and the control, format and HTML helpers."""

from __future__ import annotations

import contextlib
import html
import inspect
import re

import ipywidgets as widgets
import numpy as np
import plotly.graph_objects as go

from .. import plots
from .._checks import check_vector
from ..pendant import JOINT_NAMES
from ..robots import RobotModel

__all__ = [
    "DRAG_HINT",
    "App",
    "JointApp",
    "PlayerApp",
    "MoveApp",
    "APP_RETURNS",
    "builds",
    "check_int",
    "look",
    "joint_slider",
    "slider",
    "figure_widget",
    "side_by_side",
    "column",
    "heading",
    "html_widget",
    "key_html",
    "status_box",
    "verdict_html",
    "rows_table",
    "fmt_values",
    "fmt_pm",
    "OK_COLOR",
    "WARN_COLOR",
    "BAD_COLOR",
]

#: Colours of a verdict: fine, a warning, a failure.
OK_COLOR, WARN_COLOR, BAD_COLOR = "#1a7f37", "#b35900", "#b3261e"

#: What the heading of a column of sliders says about them.
DRAG_HINT = "(drag, or click a number and type)"


#: The Returns section of every app's function (:func:`builds` adds it before Examples).
APP_RETURNS = (
    "Returns",
    "-------",
    "{name}",
    "    The app, an ``ipywidgets.VBox``: display it as the last expression of a cell.",
    "",
)


def builds(cls):
    """Decorator of an app's function ``f(*args, **kwargs)`` that returns ``cls(*args, **kwargs)``.

    The parameters are written once, in ``cls.__init__``; ``f`` shows their signature (in
    ``help()``, an IDE and the docs) and keeps its own name, docstring and examples. Its
    docstring gets the Returns section all apps share (:data:`APP_RETURNS`), before Examples.

    Examples
    --------
    >>> class Demo:
    ...     def __init__(self, q0, *, width=560):
    ...         self.q0, self.width = q0, width
    >>> @builds(Demo)
    ... def demo(*args, **kwargs):
    ...     '''A demo app.
    ...
    ...     Examples
    ...     --------
    ...     '''
    ...     return Demo(*args, **kwargs)
    >>> print(inspect.signature(demo))
    (q0, *, width=560) -> 'Demo'
    >>> demo([0.0] * 6, width=300).width
    300
    >>> print(demo.__doc__.split("Returns")[1].split("Examples")[0].strip())
    -------
        Demo
            The app, an ``ipywidgets.VBox``: display it as the last expression of a cell.
    """

    def decorate(f):
        f.__signature__ = inspect.signature(cls).replace(return_annotation=cls.__name__)
        doc = f.__doc__ or ""
        examples = re.search(r"^([ \t]*)Examples\n", doc, re.MULTILINE)
        if examples is None or re.search(r"^[ \t]*Returns\n", doc, re.MULTILINE):
            raise TypeError(f"{f.__name__}: expected a docstring with Examples and no Returns")
        indent = examples.group(1)
        lines = (f"{indent}{line}".format(name=cls.__name__).rstrip() for line in APP_RETURNS)
        returns = "".join(f"{line}\n" for line in lines)
        f.__doc__ = doc[: examples.start()] + returns + doc[examples.start() :]
        return f

    return decorate


class App(widgets.VBox):
    """Base of every labkit app: controls -> plain state function -> figure -> readout.

    :meth:`update` reads the controls and computes the state with the app's plain state
    function (:meth:`_compute`), applies the trace and layout updates to ``figure`` (a
    ``go.FigureWidget``) in one ``batch_update``, then sets ``readout`` (HTML). A subclass
    builds its controls, ``figure`` and ``readout``, calls :meth:`_observe` on the controls, and
    defines what differs:

    - ``_compute()``: the state for the current controls (required);
    - ``_traces(state)``: ``{tag: {...}}`` for :func:`labkit.plots.update_traces` (default
      ``state.traces``);
    - ``_layout(state)``: layout changes (default none);
    - ``_readout(state)``: the readout's HTML (default: the readout stays as it is);
    - ``_show(state)``: what else changes after the figure (a second figure, a table); the
      default sets the readout.
    """

    state = None
    _quiet = False

    def __init__(self, children, *, css_class: str):
        super().__init__(children)
        self.add_class(css_class)

    def update(self):
        """Recompute from the controls and update the figure and the readout in place."""
        return self._draw(self._compute())

    def _draw(self, state):
        self.state = state
        with self.figure.batch_update():
            plots.update_traces(self.figure, self._traces(state))
            layout = self._layout(state)
            if layout:
                self.figure.update_layout(layout)
        self._show(state)
        return state

    def _compute(self):  # pragma: no cover - every app defines it
        raise TypeError(f"{type(self).__name__} must define _compute(), the app's plain update")

    def _traces(self, state) -> dict:
        return state.traces

    def _layout(self, state) -> dict | None:
        return None

    def _readout(self, state) -> str | None:
        return None

    def _show(self, state) -> None:
        text = self._readout(state)
        if text is not None:
            self.readout.value = text

    def _observe(self, controls, handler=None) -> None:
        """Call ``handler`` when a control's value changes (default: :meth:`update`, unless
        quiet)."""
        for w in controls:
            w.observe(handler or self._on_change, names="value")

    def _on_change(self, change) -> None:
        if not self._quiet:
            self.update()

    @contextlib.contextmanager
    def _quietly(self):
        """Set several controls with no update in between (the caller updates once after)."""
        self._quiet = True
        try:
            yield
        finally:
            self._quiet = False


class JointApp(App):
    """An app driven by six joint sliders [°]: ``sliders``, and ``q`` in radians."""

    def _make_joint_sliders(self, q, model: RobotModel, *, on_grid: bool = False) -> list:
        """Six sliders at ``q`` [rad] within the model's limits (``on_grid``: rounded to 0.1°,
        the sliders' step, so that the browser does not correct them on display)."""
        lo, hi = np.rad2deg(model.q_min), np.rad2deg(model.q_max)
        deg = np.round(np.rad2deg(q), 1) if on_grid else np.rad2deg(q)
        self.sliders = [joint_slider(i, d, lo[i], hi[i]) for i, d in enumerate(deg)]
        self._observe(self.sliders)
        return self.sliders

    def _joint_column(self, *below, hint: str = DRAG_HINT) -> widgets.VBox:
        """The left column: the heading "Joint angles", the six sliders, then ``below``."""
        return column([heading("Joint angles", hint), *self.sliders, *below], 450)

    @property
    def q(self) -> np.ndarray:
        """Current joint angles [rad], shape (6,)."""
        return np.deg2rad([s.value for s in self.sliders])

    @q.setter
    def q(self, value) -> None:
        qa = check_vector(value, "q", 6)
        with self._quietly():
            for s, d in zip(self.sliders, np.rad2deg(qa), strict=True):
                s.value = float(np.clip(d, s.min, s.max))
        self.update()


class PlayerApp(App):
    """An app that plays frames: ``play`` (ipywidgets.Play) linked to ``frame`` (IntSlider).

    Moving ``frame`` (dragging, or Play) calls ``show(k)``, which redraws only what changes
    from frame to frame; :meth:`update` recomputes everything.
    """

    def _make_player(
        self,
        n_last: int,
        interval_ms: int,
        description: str = "time step",
        width: str | None = None,
    ) -> widgets.HBox:
        """``play`` and ``frame`` over frames 0..n_last, in one row (returned); moving ``frame``
        calls ``show(k)``."""
        n = max(int(n_last), 0)
        self.play = widgets.Play(
            value=0, min=0, max=n, step=1, interval=int(interval_ms), description="Play"
        )
        layout = widgets.Layout(width=width) if width else widgets.Layout()
        self.frame = widgets.IntSlider(
            value=0, min=0, max=n, description=description, continuous_update=True, layout=layout
        )
        widgets.jslink((self.play, "value"), (self.frame, "value"))
        self.frame.observe(self._on_frame, names="value")
        return widgets.HBox([self.play, self.frame])

    def _set_last_frame(self, n: int) -> None:
        """Let the player run to frame ``n`` (the shown frame is clipped to it, not redrawn)."""
        with self._quietly():
            self.play.max = n
            self.frame.max = n  # ipywidgets clips the value to the new maximum

    def _on_frame(self, change) -> None:
        if not self._quiet:
            self.show(change["new"])

    def _clip_frame(self, k, n: int) -> int:
        return int(min(max(int(k), 0), n - 1))

    def show(self, k: int):  # pragma: no cover - every player defines it
        raise TypeError(f"{type(self).__name__} must define show(k), the frame's redraw")


class MoveApp(PlayerApp):
    """A player of a move in a number of time steps that the ``steps`` box (BoundedIntText)
    sets: a new number recomputes the move."""

    def _make_steps(self, n: int, max_steps: int, interval_ms: int) -> widgets.HBox:
        """``steps`` at ``n`` (1..max_steps), ``play`` and ``frame`` over 0..n, in one row."""
        self.steps = widgets.BoundedIntText(
            value=n, min=1, max=max_steps, description="time steps", **look(width_px=170)
        )
        player = self._make_player(n, interval_ms)
        self._observe([self.steps])
        return widgets.HBox([*player.children, self.steps])

    def update(self):
        """Recompute the move with the number of time steps in the box and redraw it."""
        self._set_last_frame(int(self.steps.value))
        return super().update()


def check_int(x, name: str, lo: int, hi: int | None = None, *, what: str = "an integer") -> int:
    """``x`` as an int in ``lo..hi`` (``>= lo`` without ``hi``); bools are refused."""
    ok = not isinstance(x, bool) and isinstance(x, int | np.integer)
    if ok and x >= lo and (hi is None or x <= hi):
        return int(x)
    where = f">= {lo}" if hi is None else f"in {lo}..{hi}"
    raise ValueError(f"{name}: expected {what} {where}, got {x!r}")


def look(label_px: int | None = None, width_px: int = 420) -> dict:
    """The apps' look of a control: ``style`` (label width [px]) and ``layout`` (width [px])."""
    style = {} if label_px is None else {"style": {"description_width": f"{label_px}px"}}
    return {**style, "layout": widgets.Layout(width=f"{width_px}px")}


def slider(
    description: str,
    value: float,
    lo: float,
    hi: float,
    step: float,
    *,
    integer: bool = False,
    fmt: str = ".1f",
    label_px: int = 110,
    width_px: int = 420,
    continuous: bool = True,
) -> widgets.FloatSlider | widgets.IntSlider:
    """A FloatSlider (an IntSlider with ``integer``) with the apps' look.

    ``value`` is clipped to ``lo..hi``; ``fmt`` is a FloatSlider's readout format.
    """
    kind = int if integer else float
    extra = {} if integer else {"readout_format": fmt}
    return (widgets.IntSlider if integer else widgets.FloatSlider)(
        value=kind(np.clip(value, lo, hi)),
        min=kind(lo),
        max=kind(hi),
        step=kind(step),
        description=description,
        continuous_update=continuous,
        **extra,
        **look(label_px, width_px),
    )


def joint_slider(i: int, value_deg: float, lo_deg: float, hi_deg: float) -> widgets.FloatSlider:
    """The slider of joint ``i`` (0..5) in degrees, 0.1° steps, labelled as the pendant does."""
    return slider(f"q{i + 1} {JOINT_NAMES[i]} [°]", value_deg, lo_deg, hi_deg, 0.1, width_px=440)


def figure_widget(fig, width: int, height: int | None = None, **layout) -> go.FigureWidget:
    """``fig`` (a go.Figure, changed in place) as a FigureWidget of an explicit size.

    The size is explicit because a FigureWidget does not follow its container's size inside
    ipywidgets boxes (plotly/plotly.py#4027) and would stay at plotly's default 700 px. The
    ``layout`` changes are made before the widget exists: no update messages at start-up.
    """
    size = {"width": int(width)} if height is None else {"width": int(width), "height": int(height)}
    fig.update_layout(**size, **layout)
    return go.FigureWidget(fig)


def side_by_side(left, right) -> widgets.HBox:
    """Controls on the left, the figure on the right; wraps below on narrow screens."""
    return widgets.HBox(
        [left, right], layout=widgets.Layout(flex_flow="row wrap", align_items="flex-start")
    )


def column(items, width_px: int) -> widgets.VBox:
    """``items`` (widgets) one below the other in a column ``width_px`` wide."""
    return widgets.VBox(list(items), layout=widgets.Layout(width=f"{int(width_px)}px"))


def heading(title: str, hint: str = DRAG_HINT) -> widgets.HTML:
    """A column's heading: ``title`` in bold, then ``hint`` (HTML)."""
    return widgets.HTML(f"<b>{title}</b> {hint}" if hint else f"<b>{title}</b>")


def html_widget(css_class: str, value: str = "") -> widgets.HTML:
    """An HTML widget (a readout, a table, a status line) with the CSS class ``css_class``."""
    w = widgets.HTML(value)
    w.add_class(css_class)
    return w


def key_html(text: str) -> str:
    """A grey line that says what the colours and markers of a figure mean (HTML)."""
    return f"<span style='font-size:90%;color:#555'>{text}</span>"


def status_box(body: str, color: str) -> str:
    """``body`` (HTML) beside a coloured bar (:data:`OK_COLOR`, :data:`WARN_COLOR`...)."""
    return (
        f"<div style='border-left:4px solid {color};padding:4px 8px;font-family:monospace;"
        f"font-size:90%;white-space:normal'>{body}</div>"
    )


def rows_table(rows, *, nowrap: bool = False) -> str:
    """``(label, value)`` text pairs as a two-column HTML table (the text is escaped)."""
    style = "white-space:nowrap;padding-right:1em" if nowrap else "padding-right:12px"
    label = "{}" if nowrap else "<b>{}</b>"
    body = "".join(
        f"<tr><td style='{style}'>{label.format(html.escape(a))}</td><td>{html.escape(b)}</td></tr>"
        for a, b in rows
    )
    return f"<table>{body}</table>"


def fmt_values(v, scale: float = 1.0, dec: int = 3) -> str:
    """``"a, b, c"``: the values times ``scale`` with ``dec`` decimals (no "-0.000")."""
    return ", ".join(f"{float(a) * scale + 0.0:.{dec}f}" for a in np.atleast_1d(v))


def fmt_pm(v, s, scale: float = 1.0, dec: int = 3) -> str:
    """``"a ± sa, b ± sb"``: values and their standard deviations times ``scale``."""
    return ", ".join(
        f"{float(a) * scale:.{dec}f} ± {float(b) * scale:.{dec}f}"
        for a, b in zip(np.atleast_1d(v), np.atleast_1d(s), strict=True)
    )


def verdict_html(text: str, color: str) -> str:
    """A one-line verdict in ``color`` beside a bar of that colour (the text is escaped)."""
    return (
        f"<div style='border-left:4px solid {color};padding:2px 6px;margin:4px 0'>"
        f"<b style='color:{color}'>{html.escape(text)}</b></div>"
    )

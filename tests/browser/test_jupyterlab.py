"""Every chapter runs in a real JupyterLab in Chromium: Run All, no errors, figures and widgets.

Parametrized over ``notebooks/*.ipynb``, so new chapters are covered without editing this file.
What a notebook must show is read from its source: a notebook that calls ``lk.plots`` figure
builders or ``lk.widgets`` apps must render plotly figures (a WebGL canvas or an SVG inside
``.js-plotly-plot``); one that builds widgets must render them; one with
``lk.widgets.joint_sliders(`` must react to a dragged slider by changing the figure's data.
A screenshot of each notebook and of each figure/widget output goes to artifacts/screenshots/.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

pytestmark = [pytest.mark.browser, pytest.mark.slow]

NOTEBOOKS = Path(__file__).resolve().parents[2] / "notebooks"
RUN_TIMEOUT_MS = 240_000
# rendered rich outputs (JupyterLab gives them no data-mime-type attribute)
PLOTLY_OUT = ".jp-OutputArea-output.jp-RenderedPlotly"
WIDGET_OUT = ".jp-OutputArea-output:has(> .jupyter-widgets)"

# JS helpers evaluated in the page
_CELL_STATE = """() => {
  const cells = Array.from(_panel().querySelectorAll('.jp-Notebook .jp-CodeCell'));
  const prompts = cells.map(c => (c.querySelector('.jp-InputPrompt') || {}).textContent || '');
  const ind = _panel().querySelector('.jp-Notebook-ExecutionIndicator');
  return {n: cells.length, prompts, status: ind ? ind.getAttribute('data-status') : null};
}"""
_ALL_RUN = """() => {
  const cells = Array.from(_panel().querySelectorAll('.jp-Notebook .jp-CodeCell'));
  const ind = _panel().querySelector('.jp-Notebook-ExecutionIndicator');
  const idle = ind && ind.getAttribute('data-status') === 'idle';
  return idle && cells.length > 0 && cells.every((c, i) => {
    const t = ((c.querySelector('.jp-InputPrompt') || {}).textContent || '').trim();
    return t === `[${i + 1}]:`;
  });
}"""
_ERRORS = """() => {
  const sel = '.jp-OutputArea-output[data-mime-type="application/vnd.jupyter.stderr"],'
            + '.jp-OutputArea-output[data-mime-type="application/vnd.jupyter.error"]';
  const out = Array.from(_panel().querySelectorAll(sel)).map(e => e.textContent.slice(0, 500));
  for (const e of _panel().querySelectorAll('.jp-OutputArea-output')) {
    const t = e.textContent;
    if (/Error displaying widget|Failed to load model class|Traceback \\(most recent call/.test(t))
      out.push(t.slice(0, 500));
  }
  return out;
}"""
_PLOTS = """() => Array.from(_panel().querySelectorAll('.jp-Notebook .js-plotly-plot')).map(gd => {
  const r = gd.getBoundingClientRect();
  const canvas = gd.querySelector('canvas'); const svg = gd.querySelector('svg.main-svg');
  const cr = canvas ? canvas.getBoundingClientRect() : null;
  return {w: r.width, h: r.height, canvas: !!canvas, cw: cr ? cr.width : 0, ch: cr ? cr.height : 0,
          svg: !!svg, traces: (gd.data || []).length,
          nowebgl: /WebGL is not supported|webgl/i.test(gd.textContent || '')};
})"""
_COUNT = """(sel) => _panel().querySelectorAll(sel).length"""
_TRACE_X = """([sel, tag]) => {
  const gd = _panel().querySelector(sel + ' .js-plotly-plot');
  if (!gd || !gd.data) return null;
  const t = gd.data.find(t => t.meta && t.meta.tag === tag);
  return t ? Array.from(t.x).map(v => Math.round(v * 1e6)) : null;
}"""


def _notebooks() -> list[Path]:
    return sorted(p for p in NOTEBOOKS.glob("*.ipynb"))


def _source(path: Path) -> str:
    nb = json.loads(path.read_text(encoding="utf-8"))
    return "\n".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code")


def _expects(source: str) -> dict:
    figure_calls = re.findall(r"lk\.plots\.\w*figure\(", source)
    widget_calls = re.findall(r"lk\.widgets\.(joint_sliders|\w+_app)\(", source)
    return {
        "plots": bool(figure_calls or widget_calls),
        "widgets": bool(widget_calls),
        "sliders": "lk.widgets.joint_sliders(" in source,
        "animation": "lk.widgets.animation_app(" in source,
        "plotly_animation": "lk.plots.animation_figure(" in source,
    }


def _run_all(page) -> None:
    """Kernel ▸ Restart Kernel and Run All Cells…, as a student does.

    The restart makes the run independent of when the page's kernel connection became ready,
    and numbers the cells 1..n, which tells a finished run from the committed execution counts
    of the checked cells.
    """
    page.get_by_role("menuitem", name="Kernel", exact=True).click()
    item = re.compile(r"^Restart Kernel and Run All Cells")
    page.get_by_role("menuitem", name=item).first.click()
    page.locator(".jp-Dialog .jp-mod-accept").click()


def _open(page, lab_server, name: str) -> None:
    # every query below looks only at the notebook panel on show
    page.add_init_script(
        "window._panel = () => document.querySelector("
        "'.jp-NotebookPanel:not(.lm-mod-hidden)') || document;"
    )
    page.goto(lab_server.lab_url(name))
    page.wait_for_selector(".jp-NotebookPanel .jp-Notebook .jp-Cell", timeout=90_000)
    # the kernel is connected when the status bar reads "<kernel name> | Idle"
    page.wait_for_function(
        "() => /\\|\\s*Idle/.test((document.querySelector('#jp-main-statusbar')"
        " || document.body).textContent)",
        timeout=90_000,
    )
    page.wait_for_timeout(1000)


def _drag_slider(page, app_selector: str, index: int = 0, dx: int = 80) -> None:
    handle = page.locator(f"{app_selector} .noUi-handle").nth(index)
    handle.scroll_into_view_if_needed()
    box = handle.bounding_box()
    assert box is not None, "the joint slider handle is not visible"
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    for k in range(1, 9):
        page.mouse.move(x + dx * k / 8, y)
    page.mouse.up()


def _screenshot_notebook(page, path: Path) -> None:
    """The whole notebook in one picture: the viewport is made as tall as the notebook."""
    size = page.viewport_size
    height = page.evaluate(
        "() => { const p = _panel().querySelector('.jp-WindowedPanel-outer')"
        " || _panel().querySelector('.jp-Notebook'); return p.scrollHeight; }"
    )
    page.set_viewport_size({"width": size["width"], "height": min(int(height) + 200, 16000)})
    page.evaluate(
        "() => _panel().querySelectorAll('.jp-WindowedPanel-outer, .jp-Notebook')"
        ".forEach(e => { e.scrollTop = 0; })"
    )
    page.wait_for_timeout(1500)  # let plotly redraw at the new size
    page.screenshot(path=str(path))
    page.set_viewport_size(size)
    page.wait_for_timeout(500)


_SLIDER_STATE = """(app) => {
  const root = _panel().querySelector(app);
  const readout = root.querySelector('.widget-readout');
  const row = root.querySelector('.labkit-ik-table tr[style*="background"]');
  const cells = row ? Array.from(row.querySelectorAll('td')).map(td => td.textContent) : [];
  return {slider: readout ? readout.textContent : null,
          q1_table: cells.length > 4 ? cells[4] : null,
          pose: root.querySelector('.labkit-readout').textContent};
}"""


def _check_joint_sliders(page, name: str, shot: Path) -> None:
    """Drag q1 and require the figure, the readout and the IK table to follow it."""
    app = ".labkit-joint-sliders"
    before = page.evaluate(_TRACE_X, [app, "robot/joints"])
    assert before, f"{name}: the slider app's figure has no robot/joints trace"
    pose_before = page.evaluate(_SLIDER_STATE, app)["pose"]
    _drag_slider(page, app, index=0, dx=25)
    page.wait_for_function(
        f"(b) => JSON.stringify(({_TRACE_X})(['{app}', 'robot/joints'])) !== JSON.stringify(b)",
        arg=before,
        timeout=30_000,
    )
    # settled: the highlighted IK row shows the slider's q1 (wrapped to (-180, 180])
    page.wait_for_function(
        f"""() => {{ const s = ({_SLIDER_STATE})('{app}');
            if (s.slider === null || s.q1_table === null) return false;
            const v = parseFloat(s.slider.replace('\u2212', '-'));
            const w = ((v + 180) % 360 + 360) % 360 - 180;
            return Math.abs((w <= -180 ? w + 360 : w) - parseFloat(s.q1_table)) < 0.11; }}""",
        timeout=30_000,
    )
    state = page.evaluate(_SLIDER_STATE, app)
    assert state["pose"] != pose_before, f"{name}: the pendant readout did not follow the slider"
    page.mouse.move(0, 0)
    page.locator(app).screenshot(path=str(shot))


def _check_animation(page, name: str) -> None:
    """Press Play in the animation app and require the time step and the robot to advance."""
    app = ".labkit-animation"
    before = page.evaluate(_TRACE_X, [app, "robot/joints"])
    assert before, f"{name}: the animation app's figure has no robot/joints trace"
    page.locator(f"{app} .widget-play button").first.click()
    page.wait_for_function(
        f"(b) => JSON.stringify(({_TRACE_X})(['{app}', 'robot/joints'])) !== JSON.stringify(b)",
        arg=before,
        timeout=30_000,
    )


_ANIMATED_JOINTS = """() => {
  const gd = Array.from(_panel().querySelectorAll('.jp-Notebook .js-plotly-plot'))
    .find(g => g._transitionData && g._transitionData._frames
               && g._transitionData._frames.length > 0);
  if (!gd) return null;
  const t = gd.data.find(t => t.meta && t.meta.tag === 'robot/joints');
  return t ? JSON.stringify(t.x) : null;  // typed array, or {dtype, bdata} from the JSON
}"""


def _check_plotly_animation(page, name: str) -> None:
    """Press ▶ Play of the plotly animation (lk.plots.animation_figure): the robot must move."""
    before = page.evaluate(_ANIMATED_JOINTS)
    assert before, f"{name}: no plotly animation with frames and a robot/joints trace"
    button = page.locator(
        ".jp-NotebookPanel:not(.lm-mod-hidden) .updatemenu-button", has_text="Play"
    ).first
    button.scroll_into_view_if_needed()
    button.click()
    page.wait_for_function(
        f"(b) => JSON.stringify(({_ANIMATED_JOINTS})()) !== JSON.stringify(b)",
        arg=before,
        timeout=30_000,
    )


@pytest.mark.parametrize("notebook", _notebooks(), ids=lambda p: p.stem)
def test_notebook_runs_and_renders(notebook: Path, lab_server, browser_context, screenshot_dir):
    expects = _expects(_source(notebook))
    page = browser_context.new_page()
    console_errors = []
    page.on("pageerror", lambda exc: console_errors.append(str(exc)))
    try:
        _open(page, lab_server, notebook.name)
        _run_all(page)
        try:
            page.wait_for_function(_ALL_RUN, timeout=RUN_TIMEOUT_MS)
        except Exception as exc:  # a clear message instead of a bare timeout
            raise AssertionError(
                f"{notebook.name}: Run All did not finish: {page.evaluate(_CELL_STATE)}"
            ) from exc
        page.wait_for_timeout(1500)  # let the last figures and widgets draw

        errors = page.evaluate(_ERRORS)
        assert errors == [], f"{notebook.name}: error output after Run All: {errors}"

        if expects["plots"]:
            page.wait_for_function(
                "() => _panel().querySelectorAll('.jp-Notebook .js-plotly-plot canvas,"
                " .jp-Notebook .js-plotly-plot svg.main-svg').length > 0",
                timeout=60_000,
            )
        try:  # every figure drawn with its data (widgets draw a moment after the cell ends)
            page.wait_for_function(
                "() => Array.from(_panel().querySelectorAll('.jp-Notebook .js-plotly-plot'))"
                ".every(gd => (gd.data || []).length > 0"
                " && gd.querySelector('canvas, svg.main-svg'))",
                timeout=60_000,
            )
        except Exception:  # noqa: BLE001 - the assertions below say which figure is wrong
            pass
        plots = page.evaluate(_PLOTS)
        if expects["plots"]:
            assert plots, f"{notebook.name}: no plotly figure was rendered"
        for i, p in enumerate(plots):
            assert not p["nowebgl"], f"{notebook.name}: figure {i} says WebGL is unavailable"
            assert p["w"] > 100 and p["h"] > 100, f"{notebook.name}: figure {i} is tiny: {p}"
            assert p["canvas"] or p["svg"], f"{notebook.name}: figure {i} has no canvas/svg: {p}"
            assert p["traces"] > 0, f"{notebook.name}: figure {i} has no traces"
        n_widgets = page.evaluate(_COUNT, WIDGET_OUT)
        if expects["widgets"]:
            assert n_widgets > 0, f"{notebook.name}: no widget output was rendered"
            page.wait_for_function(
                f"() => _panel().querySelectorAll('{WIDGET_OUT} .js-plotly-plot"
                " canvas').length > 0",
                timeout=60_000,
            )

        page.mouse.move(0, 0)  # no hover labels in the pictures
        _screenshot_notebook(page, screenshot_dir / f"{notebook.stem}.png")
        panel = ".jp-NotebookPanel:not(.lm-mod-hidden)"
        outputs = page.locator(f"{panel} :is({PLOTLY_OUT}, {WIDGET_OUT})")
        for k in range(outputs.count()):
            out = outputs.nth(k)
            out.scroll_into_view_if_needed()
            page.wait_for_timeout(300)
            out.screenshot(path=str(screenshot_dir / f"{notebook.stem}-output{k + 1}.png"))

        if expects["sliders"]:
            _check_joint_sliders(
                page, notebook.name, screenshot_dir / f"{notebook.stem}-slider-moved.png"
            )
        if expects["animation"]:
            _check_animation(page, notebook.name)
        if expects["plotly_animation"]:
            _check_plotly_animation(page, notebook.name)
        assert console_errors == [], f"{notebook.name}: JavaScript errors: {console_errors}"
    finally:
        page.close()

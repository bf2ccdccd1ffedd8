"""``make demo-lab`` in a real browser: the lecturer's notebook (notebooks/demo/demo.ipynb)
in JupyterLab started as ``autograder.lab.lecture.serve lab`` starts it.

Its own server: the session's ``lab_server`` has test settings (news off)
that would hide what is tested here, so this one gets only what ``serve``
gives it: its command line (``serve.lab_command``) and its private config
folder (``serve.lab_config_dir``), plus a token, a free port and the temp
copy of notebooks/ as its root (Lab autosaves: never the repo's file).

Checked: Lab asks no news question (no pop-up; the notification setting
``fetchNews`` defaults to "false" as Lab serves its schema), the notebook's lecture app cell
shows the lecture page's app with its views drawn at ``style.VIEW_SIZE`` (not
the workbook's 640x480), and the app has no "drag" toggle (dragging a target
is the page's press-and-drag).
"""
from __future__ import annotations

import time

import pytest

from .console_log import ConsoleLog
from .lab_notebook import OPEN_TIMEOUT_MS, RUN_TIMEOUT_MS, LabNotebook

NOTEBOOK = "demo/demo.ipynb"
NEWS_QUESTION = "official Jupyter news"
"""Part of the text of JupyterLab 4's news pop-up."""


@pytest.fixture(scope="module")
def demo_lab(workspace, tmp_path_factory):
    import secrets

    from autograder.lab.lecture import serve

    from .lab_server import JupyterServer, free_port

    state = tmp_path_factory.mktemp("demo-lab")
    config = serve.lab_config_dir(state / "lecture-lab-config")
    server = JupyterServer.__new__(JupyterServer)
    port, token = free_port(), secrets.token_hex(16)
    command = serve.lab_command(port=port, root=workspace / "notebooks") + [
        "--no-browser", "--ServerApp.port_retries=0", f"--IdentityProvider.token={token}",
        "--LabApp.expose_app_in_browser=True"]
    server._start(command, workspace / "notebooks", state / "server",
                  {"JUPYTER_CONFIG_DIR": str(config), "KINLIB_ANSWERS": str(workspace / "answers"),
                   "KINLIB_CACHE": str(workspace / "kinlib-cache")},
                  port, token, voila=False)
    yield server
    server.stop()


@pytest.fixture(scope="module")
def demo(browser, demo_lab):
    """demo.ipynb open in Lab, its code cells run up to the one that builds the lecture app."""
    page = browser.new_page()
    page.set_viewport_size({"width": 1920, "height": 1080})
    page.console = ConsoleLog(page)
    lab = LabNotebook(page, demo_lab, NOTEBOOK)
    started = time.monotonic()
    lab.open()
    app_cell = page.evaluate(f"""() => {{
        const panel = {PANEL};
        return panel.content.widgets.findIndex(
            c => c.model.type === 'code' && c.model.sharedModel.getSource().includes('lecture_app()'));
    }}""")
    assert app_cell > 0, "demo.ipynb has no cell calling lecture_app()"
    for index in range(app_cell + 1):
        page.evaluate(f"""(index) => {{
            const panel = {PANEL};
            if (panel.content.widgets[index].model.type !== 'code') return;
            panel.content.activeCellIndex = index;
            window.jupyterapp.commands.execute('notebook:run-cell');
        }}""", index)
        page.wait_for_function(f"""(index) => {{
            const panel = {PANEL};
            const cell = panel.content.widgets[index];
            return cell.model.type !== 'code' || (cell.model.executionCount !== null
                   && panel.sessionContext.session.kernel.status === 'idle');
        }}""", arg=index, timeout=RUN_TIMEOUT_MS, polling=250)
    page.locator(".kin-tabs").wait_for(state="visible", timeout=OPEN_TIMEOUT_MS)
    page.locator(".kin-view canvas").first.wait_for(state="visible", timeout=OPEN_TIMEOUT_MS)
    print(f"demo-lab: lecture app shown {time.monotonic() - started:.1f} s after goto")
    yield page, lab
    lab.shutdown_kernel()
    page.console.detach()
    page.close()


PANEL = (f"Array.from(window.jupyterapp.shell.widgets('main'))"
         f".find(w => w.context && w.context.path === '{NOTEBOOK}')")


def test_demo_lab_asks_no_news_question(demo, screenshot):
    page, lab = demo
    screenshot(page, "demo-lab")
    # The app is up (fixture), so Lab has long since asked, if it were going to.
    assert lab.error_outputs() == []
    fetch_news = page.evaluate("""async () => {
        const settings = await window.jupyterapp.serviceManager.settings.fetch(
            '@jupyterlab/apputils-extension:notification');
        return settings.schema.properties.fetchNews.default; }""")
    assert fetch_news == "false", "Lab did not take serve's notification defaults (overrides.json)"
    assert page.get_by_text(NEWS_QUESTION).count() == 0, "Lab shows the news pop-up"


def test_demo_lab_shows_the_lecture_apps_views_and_no_drag_toggle(demo):
    from autograder.lab.lecture.style import VIEW_SIZE

    page, _ = demo
    canvases = page.locator(".kin-tabs .kin-view canvas")
    sizes = {tuple(s) for s in canvases.evaluate_all("(cs) => cs.map(c => [c.width, c.height])")}
    print(f"lecture app canvases drawn at {sizes}")
    assert sizes == {tuple(VIEW_SIZE)}, f"views drawn at {sizes}, not the page's {VIEW_SIZE}"
    assert page.locator(".jp-OutputArea-output canvas[width='640'][height='480']").count() == 0
    drag = page.locator(".jp-OutputArea-output").get_by_role("button", name="drag", exact=True)
    toggles = page.locator(".jp-OutputArea-output .widget-toggle-button", has_text="drag")
    assert drag.count() == 0 and toggles.count() == 0, "a 'drag' toggle is shown"

"""End to end in a real browser: JupyterLab serves a notebook, headless Chromium runs it and moves a μ slider.

What a reader of the course does by hand, done by Playwright (sync API) in Debian's Chromium:

1. start JupyterLab on 127.0.0.1 (a free port, a random token, the same Python as the tests);
2. open the notebook, wait for its kernel, clear every output, and run all cells from the Run menu;
3. check that no cell shows an error (a traceback or an error rendered on stderr);
4. move the ipywidgets slider labelled "μ" (typing a value into its readout, as a reader can; in the
   course it is rdkbook.course.widgets.mu_slider, a FloatLogSlider);
5. check that the line the widget's callback prints (``plan: ...``) changes, a figure is drawn, and
   still no cell shows an error.

Each server and the browser are shut down in fixture finalizers: the server over its REST API, then its
process group and every process it started (kernels run in sessions of their own) are killed.

The documentation site gets the same reader: ``tests/conftest.py``'s ``docs_site`` builds it, a static
HTTP server on 127.0.0.1 serves it, and Chromium opens a notebook's page and checks that its figures
load (every request to anywhere else is refused, so the page is checked as it stands without a network).

Without Chromium or the playwright package the tests skip, except under CI=true, where they fail.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import os
import re
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.parse
import urllib.request
from pathlib import Path

import nbformat
import pytest

try:
    from playwright.sync_api import Error as PlaywrightError
    from playwright.sync_api import sync_playwright
except ImportError:  # pragma: no cover - depends on the environment
    sync_playwright = None
    PlaywrightError = Exception

REPO = Path(__file__).resolve().parent.parent
NOTEBOOK_06 = "notebooks/06-example-1.ipynb"

CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]

# Generous limits: the machine has two cores and may be busy with other work.
SERVER_START_TIMEOUT = 120  # s, for JupyterLab to answer its REST API
PAGE_TIMEOUT = 120  # s, for JupyterLab's page and the notebook's kernel to be ready
RUN_ALL_TIMEOUT = 300  # s, for "Run All Cells" (nbval allows each cell 300 s too)
REPLAN_TIMEOUT = 120  # s, for the widget's callback to print its new line after the slider moves
POLL = 0.2  # s, between two looks at the page

PANEL = ".jp-NotebookPanel:not(.lm-mod-hidden)"  # the notebook on show
STDERR_OUTPUT = f'{PANEL} .jp-OutputArea-output[data-mime-type="application/vnd.jupyter.stderr"]'


# --------------------------------------------------------------------------------------------------
# What the environment has


def _chromium() -> str | None:
    if Path("/usr/bin/chromium").exists():
        return "/usr/bin/chromium"
    return shutil.which("chromium")


def _require_browser() -> str:
    """The Chromium executable; skip when it or playwright is missing, but fail under CI=true."""
    missing = []
    chromium = _chromium()
    if chromium is None:
        missing.append("Chromium (/usr/bin/chromium; Debian package `chromium`)")
    if sync_playwright is None:
        missing.append("the Python package playwright (see environment.txt)")
    if missing:
        reason = "browser test needs " + " and ".join(missing)
        if os.environ.get("CI") == "true":
            pytest.fail(reason + ", and CI must run it (.ci/run installs Chromium)", pytrace=False)
        pytest.skip(reason)
    return chromium


# --------------------------------------------------------------------------------------------------
# JupyterLab, as a process group of our own


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _proc_table() -> dict[int, tuple[int, str]]:
    """pid -> (parent pid, start time) for every process we can see in /proc."""
    table = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            stat = Path(f"/proc/{entry}/stat").read_text()
        except OSError:
            continue
        fields = stat.rsplit(")", 1)[1].split()  # the command name, in parentheses, may hold spaces
        table[int(entry)] = (int(fields[1]), fields[19])
    return table


def _descendants(pid: int) -> dict[int, str]:
    """pid -> start time of every process below pid (kernels leave its process group, not its tree)."""
    table = _proc_table()
    children: dict[int, list[int]] = {}
    for child, (parent, _) in table.items():
        children.setdefault(parent, []).append(child)
    found, todo = {}, list(children.get(pid, []))
    while todo:
        p = todo.pop()
        found[p] = table[p][1]
        todo.extend(children.get(p, []))
    return found


def _alive(pid: int, start_time: str) -> bool:
    """Whether pid is still the process that started at start_time (and not a zombie)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    fields = stat.rsplit(")", 1)[1].split()
    return fields[19] == start_time and fields[0] != "Z"


def _write_settings(settings_dir: Path) -> None:
    """User settings for this server only: never autosave (the repo's notebooks stay as committed),
    render every cell (no windowing), and no news or update toasts."""
    settings = {
        "docmanager-extension/plugin": '{"autosave": false}',
        "notebook-extension/tracker": '{"windowingMode": "none"}',
        "apputils-extension/notification": '{"fetchNews": "false", "checkForUpdates": false}',
    }
    for plugin, text in settings.items():
        path = settings_dir / "@jupyterlab" / f"{plugin}.jupyterlab-settings"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)


class LabServer:
    """JupyterLab on 127.0.0.1 serving root_dir, with its own settings, workspaces and runtime dirs."""

    def __init__(self, root_dir: Path):
        self.root_dir = Path(root_dir).resolve()
        self.port = _free_port()
        self.token = secrets.token_hex(24)
        self.base_url = f"http://127.0.0.1:{self.port}"
        self._tmp = tempfile.TemporaryDirectory(prefix="rdkbook-lab-", ignore_cleanup_errors=True)
        tmp = Path(self._tmp.name)
        _write_settings(tmp / "settings")
        env = dict(os.environ)
        env.update(
            JUPYTERLAB_SETTINGS_DIR=str(tmp / "settings"),
            JUPYTERLAB_WORKSPACES_DIR=str(tmp / "workspaces"),
            JUPYTER_CONFIG_DIR=str(tmp / "config"),  # no one's ~/.jupyter config
            JUPYTER_DATA_DIR=str(tmp / "data"),  # so the python3 kernel is this environment's own
            JUPYTER_RUNTIME_DIR=str(tmp / "runtime"),
            PYTHONUNBUFFERED="1",
        )
        self.log_path = tmp / "jupyterlab.log"
        self._log = open(self.log_path, "wb")  # noqa: SIM115 - closed in stop()
        cmd = [
            sys.executable, "-m", "jupyter", "lab",
            "--no-browser",
            "--allow-root",
            "--ServerApp.ip=127.0.0.1",
            f"--ServerApp.port={self.port}",
            "--ServerApp.port_retries=0",
            f"--ServerApp.root_dir={self.root_dir}",
            f"--IdentityProvider.token={self.token}",
            # Checkpoints (JupyterLab makes one when it opens a notebook) go here, not beside the notebook.
            f"--FileCheckpoints.checkpoint_dir={tmp / 'checkpoints'}",
            "--ServerApp.terminals_enabled=False",
            "--LabApp.news_url=None",
            "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
            "--LabApp.extension_manager=readonly",
            "--LabApp.expose_app_in_browser=True",  # the tests read the kernel's status from the app
        ]  # fmt: skip
        self.proc = subprocess.Popen(
            cmd,
            cwd=self.root_dir,
            env=env,
            stdin=subprocess.DEVNULL,
            stdout=self._log,
            stderr=subprocess.STDOUT,
            start_new_session=True,  # its own process group, killed as a whole in stop()
        )
        self._pgid = self.proc.pid
        try:
            self._wait_until_ready()
        except BaseException:
            self.stop()
            raise

    def log_tail(self, n: int = 40) -> str:
        try:
            return "\n".join(self.log_path.read_text(errors="replace").splitlines()[-n:])
        except OSError:
            return "(no log)"

    def _api(self, path: str, method: str = "GET", timeout: float = 5):
        request = urllib.request.Request(
            self.base_url + path, method=method, headers={"Authorization": f"token {self.token}"}
        )
        with urllib.request.urlopen(request, timeout=timeout) as response:  # noqa: S310 - 127.0.0.1 only
            return response.status

    def _wait_until_ready(self) -> None:
        deadline = time.monotonic() + SERVER_START_TIMEOUT
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"JupyterLab exited with {self.proc.returncode}:\n{self.log_tail()}")
            try:
                if self._api("/api/status") == 200:
                    return
            except (urllib.error.URLError, ConnectionError, TimeoutError):
                pass
            time.sleep(POLL)
        raise RuntimeError(f"JupyterLab did not answer within {SERVER_START_TIMEOUT} s:\n{self.log_tail()}")

    def url(self, path: str) -> str:
        return f"{self.base_url}/{path.lstrip('/')}"

    def stop(self) -> None:
        """Shut the server down (its kernels with it) and leave no process of it behind."""
        started = _descendants(self.proc.pid) if self.proc.poll() is None else {}
        if self.proc.poll() is None:
            try:
                self._api("/api/shutdown", method="POST", timeout=10)
            except (urllib.error.URLError, ConnectionError, TimeoutError):
                pass
            try:
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                pass
        for sig, grace in ((signal.SIGTERM, 10), (signal.SIGKILL, 10)):
            try:
                os.killpg(self._pgid, sig)
            except ProcessLookupError:
                break
            try:
                self.proc.wait(timeout=grace)
            except subprocess.TimeoutExpired:
                continue
            break
        self.proc.wait()
        # Kernels run in sessions (process groups) of their own: end whatever of them is left.
        for sig in (signal.SIGTERM, signal.SIGKILL):
            left = {pid: t for pid, t in started.items() if _alive(pid, t)}
            for pid in left:
                for kill in (os.killpg, os.kill):
                    try:
                        kill(pid, sig)
                    except (ProcessLookupError, PermissionError):
                        pass
            deadline = time.monotonic() + 10
            while left and time.monotonic() < deadline:
                left = {pid: t for pid, t in left.items() if _alive(pid, t)}
                time.sleep(POLL)
            if not left:
                break
        self._log.close()
        self._tmp.cleanup()


# --------------------------------------------------------------------------------------------------
# Fixtures: one browser per module, servers started on demand (one per root dir), all closed at the end


@pytest.fixture(scope="module")
def browser_context():
    chromium = _require_browser()
    with (
        tempfile.TemporaryDirectory(prefix="rdkbook-chromium-", ignore_cleanup_errors=True) as profile,
        sync_playwright() as playwright,
    ):
        context = playwright.chromium.launch_persistent_context(
            profile,  # a fresh, empty user-data dir
            executable_path=chromium,
            headless=True,
            args=CHROMIUM_ARGS,
            viewport={"width": 1400, "height": 1000},
        )
        context.set_default_timeout(PAGE_TIMEOUT * 1000)
        try:
            yield context
        finally:
            context.close()


@pytest.fixture(scope="module")
def lab_server_for():
    """lab_server_for(root_dir) -> a running LabServer serving root_dir (one per root dir per module)."""
    servers: dict[Path, LabServer] = {}

    def get(root_dir) -> LabServer:
        root_dir = Path(root_dir).resolve()
        if root_dir not in servers:
            servers[root_dir] = LabServer(root_dir)
        return servers[root_dir]

    try:
        yield get
    finally:
        for server in servers.values():
            server.stop()


@pytest.fixture
def lab_page(browser_context):
    """lab_page(server) -> a new browser tab, logged in to server (the token sets its cookie)."""
    pages = []

    def open_page(server: LabServer):
        page = browser_context.new_page()
        pages.append(page)
        page.page_errors = []  # uncaught JavaScript errors, reported when a check fails
        page.on("pageerror", lambda error: page.page_errors.append(str(error)))
        page.goto(server.url(f"api/status?token={server.token}"))
        return page

    yield open_page
    for page in pages:
        if not page.is_closed():
            page.close()


# --------------------------------------------------------------------------------------------------
# The harness


@dataclasses.dataclass
class SliderRun:
    before: str  # the output line that starts with output_prefix, before the slider moved
    after: str  # ... and after
    value_before: float  # the slider's value (as its handle shows it) before
    value_after: float  # ... and after


def _wait_for(page, predicate, timeout: float, what):
    """Poll predicate() until it returns something truthy, and return that; fail after timeout seconds,
    saying what was awaited (what: a str, or a callable giving one, to describe the page as it is then)."""
    deadline = time.monotonic() + timeout
    while True:
        result = predicate()
        if result:
            return result
        if time.monotonic() > deadline:
            what = what() if callable(what) else what
            raise AssertionError(f"timed out after {timeout:.0f} s waiting for {what}")
        page.wait_for_timeout(POLL * 1000)


_NOTEBOOK_STATE_JS = """() => {
  const dialog = document.querySelector('.jp-Dialog');
  const panel = document.querySelector('.jp-NotebookPanel:not(.lm-mod-hidden)');
  const cells = panel ? Array.from(panel.querySelectorAll('.jp-Notebook .jp-CodeCell')) : [];
  // The kernel's status as JupyterLab's model has it (window.jupyterapp: --LabApp.expose_app_in_browser).
  // It is updated as each message is handled, in the kernel's order; the status bar lags behind it.
  const app = window.jupyterapp;
  const widget = app && app.shell.currentWidget;
  const session = widget && widget.sessionContext && widget.sessionContext.session;
  const kernel = session && session.kernel;
  return {
    app: !!app,
    dialog: dialog ? dialog.innerText : null,
    kernel: kernel ? kernel.status : null,
    connection: kernel ? kernel.connectionStatus : null,
    cells: cells.map(c => ({
      prompt: (c.querySelector('.jp-InputPrompt') || {textContent: ''}).textContent.trim(),
      source: (c.querySelector('.jp-InputArea-editor') || {textContent: ''}).textContent.trim(),
    })),
  };
}"""


def _state(page) -> dict:
    return page.evaluate(_NOTEBOOK_STATE_JS)


def _kernel_idle(page) -> bool:
    """The notebook's kernel is connected and idle. A kernel-choice dialog is answered with its choice
    (the python3 kernel of this environment); any other dialog (a dead kernel, say) is a failure."""
    state = _state(page)
    if state["dialog"] is not None:
        if "Select Kernel" in state["dialog"]:
            page.locator(".jp-Dialog .jp-Dialog-button.jp-mod-accept").click()
            return False
        raise AssertionError(f"JupyterLab shows an unexpected dialog: {state['dialog']!r}")
    assert state["app"], "window.jupyterapp is missing: JupyterLab must run with --LabApp.expose_app_in_browser"
    return state["kernel"] == "idle" and state["connection"] == "connected"


def _menu(page, menu: str, command: str) -> None:
    """Click menu (a label in the menu bar), then the item that runs command (a JupyterLab command id)."""
    page.locator(".lm-MenuBar-item").filter(has_text=re.compile(rf"^{re.escape(menu)}$")).click()
    page.locator(f'.lm-Menu-item[data-command="{command}"]').click()


def _run_all_finished(page):
    """After "Run All Cells": nothing runs or waits, and every non-empty code cell ran (or one failed,
    which stops the rest)."""
    state = _state(page)
    prompts = [c["prompt"] for c in state["cells"] if c["source"]]
    if any("*" in p for p in prompts) or state["kernel"] != "idle":
        return False
    return all(re.fullmatch(r"\[\d+\]:", p) for p in prompts) or bool(_errors_shown(page))


def _errors_shown(page) -> list[str]:
    """Texts of outputs that show an error: a traceback, an exception, or a widget that failed."""
    errors = []
    for text in page.locator(STDERR_OUTPUT).all_inner_texts():
        if "Error" in text or "Traceback" in text:
            errors.append(text.strip())
    for text in page.locator(f"{PANEL} .jp-OutputArea-output").all_inner_texts():
        if "Error displaying widget" in text or "Failed to load model class" in text:
            errors.append(text.strip())
    return errors


def _assert_no_errors(page, when: str) -> None:
    errors = _errors_shown(page)
    assert not errors, f"{when}, the notebook shows {len(errors)} error(s); the first:\n{errors[0][:3000]}"


def _slider_value(handle) -> float:
    """The value the slider shows, from its handle: aria-valuetext holds it in full (aria-valuenow is
    rounded to one decimal). The view sets both from the widget's model."""
    text = handle.get_attribute("aria-valuetext")
    try:
        return float(text)
    except (TypeError, ValueError):
        return float(handle.get_attribute("aria-valuenow"))


def _lines(cell, prefix: str) -> list[str]:
    return [
        line.strip()
        for text in cell.locator(".jp-RenderedText").all_inner_texts()
        for line in text.splitlines()
        if line.strip().startswith(prefix)
    ]


def _one_line(cell, prefix: str):
    """The single output line that starts with prefix (None while there is none, or more than one)."""
    lines = _lines(cell, prefix)
    return lines[0] if len(lines) == 1 else None


def run_notebook_and_move_slider(
    page,
    notebook_relpath: str,
    slider_description: str = "μ",
    output_prefix: str = "plan:",
    *,
    value: float | None = None,
    expect_figure: bool = True,
    screenshot_dir: Path | None = None,
    run_all_timeout: float = RUN_ALL_TIMEOUT,
    replan_timeout: float = REPLAN_TIMEOUT,
) -> SliderRun:
    """Open notebook_relpath in JupyterLab, run all its cells, move the slider labelled
    slider_description and check that the widget's output line starting with output_prefix changes.

    page is a tab logged in to the server that serves the notebook (its URL's origin is the server's).
    value is where the slider goes: by default a quarter or three quarters of its range, whichever is
    farther from where it is. Asserts that no cell shows an error, before and after the move. On a
    failure a screenshot is saved in screenshot_dir (if given) and named in the error.
    """
    try:
        return _run_notebook_and_move_slider(
            page, notebook_relpath, slider_description, output_prefix, value, expect_figure,
            run_all_timeout, replan_timeout,
        )  # fmt: skip
    except (AssertionError, PlaywrightError) as error:
        if screenshot_dir is not None:
            shot = Path(screenshot_dir) / "browser-failure.png"
            try:
                page.screenshot(path=str(shot), full_page=True)
                error.add_note(f"screenshot of the page: {shot}")
            except PlaywrightError:
                pass
        if getattr(page, "page_errors", None):
            error.add_note("JavaScript errors on the page:\n" + "\n".join(page.page_errors[:10]))
        raise


def _run_notebook_and_move_slider(
    page, notebook_relpath, slider_description, output_prefix, value, expect_figure,
    run_all_timeout, replan_timeout,
) -> SliderRun:  # fmt: skip
    origin = "{0.scheme}://{0.netloc}".format(urllib.parse.urlsplit(page.url))
    page.goto(f"{origin}/lab/tree/{urllib.parse.quote(notebook_relpath)}")
    page.locator(f"{PANEL} .jp-Notebook").wait_for(state="visible")
    _wait_for(page, lambda: _kernel_idle(page), PAGE_TIMEOUT, f"the kernel of {notebook_relpath} to be idle")

    # Outputs saved in the file (and their execution counts) go first, so what is checked is this run's.
    _menu(page, "Edit", "editmenu:clear-all")  # Clear Outputs of All Cells
    _wait_for(
        page,
        lambda: all(not re.search(r"\d", c["prompt"]) for c in _state(page)["cells"]),
        PAGE_TIMEOUT,
        "the saved outputs to be cleared",
    )
    _menu(page, "Run", "runmenu:run-all")  # Run All Cells
    _wait_for(page, lambda: _run_all_finished(page), run_all_timeout, f"Run All Cells in {notebook_relpath}")
    _assert_no_errors(page, "after Run All Cells")
    not_run = [i for i, c in enumerate(_state(page)["cells"]) if c["source"] and "[ ]" in c["prompt"]]
    assert not not_run, f"code cells {not_run} of {notebook_relpath} did not run"

    # (Locators given as has= are looked for inside each candidate, so they are relative ones.)
    label = page.locator(".widget-label", has_text=re.compile(rf"^\s*{re.escape(slider_description)}\s*$"))
    labelled_slider = page.locator(".widget-slider").filter(has=label)
    cells = page.locator(f"{PANEL} .jp-CodeCell").filter(has=labelled_slider)
    assert cells.count() >= 1, f"no slider labelled {slider_description!r} in {notebook_relpath}"
    cell = cells.first
    slider = cell.locator(".widget-slider").filter(has=label).first
    before = _wait_for(
        page,
        lambda: _one_line(cell, output_prefix),
        replan_timeout,
        lambda: f"one output line starting with {output_prefix!r} in the cell of the {slider_description} "
        f"slider (seen: {_lines(cell, output_prefix)})",
    )

    handle = slider.locator(".noUi-handle")
    low, high = (float(handle.get_attribute(a)) for a in ("aria-valuemin", "aria-valuemax"))
    now = _slider_value(handle)
    if value is None:
        value = low + (0.25 if now > (low + high) / 2 else 0.75) * (high - low)
    # As a reader can: type the value into the slider's readout and press Enter.
    readout = slider.locator(".widget-readout")
    readout.click()
    readout.fill(f"{value:g}")
    readout.press("Enter")
    (moved,) = _wait_for(
        page,
        lambda: (v := _slider_value(handle)) != now and (v,),
        PAGE_TIMEOUT,
        lambda: f"the {slider_description} slider to move from {now:g} to {value:g} "
        f"(its readout shows {readout.inner_text()!r})",
    )
    after = _wait_for(
        page,
        lambda: (line := _one_line(cell, output_prefix)) not in (None, before) and line,
        replan_timeout,
        lambda: f"the line starting with {output_prefix!r} to change after {slider_description} went from "
        f"{now:g} to {moved:g} (before: {before!r}; now: {_lines(cell, output_prefix)})",
    )
    # The new line came while the kernel was busy with the move; once it is idle, every output of the
    # callback (a figure, a traceback) has been handled and shown.
    _wait_for(page, lambda: _kernel_idle(page), replan_timeout, "the kernel to be idle after the replan")
    if expect_figure:
        _wait_for(
            page,
            lambda: cell.locator(".widget-output img").count() >= 1,
            PAGE_TIMEOUT,
            f"a figure in the output of the {slider_description} slider after it moved",
        )
    _assert_no_errors(page, f"after moving {slider_description}")
    return SliderRun(before=before, after=after, value_before=now, value_after=moved)


# --------------------------------------------------------------------------------------------------
# The tests

DEMO_SOURCE = '''\
def plan(mu):
    print(f"plan: time = {2*mu:.1f} s, P(success) = {1/(1+mu):.3f}")
    fig, ax = plt.subplots(figsize=(3, 2))
    ax.plot([0, 1], [0, mu])
    ax.set_title(f"mu = {mu:g}")
    plt.show()


widgets.interact(
    plan, mu=widgets.FloatSlider(value=1.0, min=0.0, max=5.0, step=0.05, description="μ", continuous_update=False)
);'''


def _write_demo_notebook(path: Path) -> None:
    """A tiny notebook of the same shape as notebook 06: an interact over a μ FloatSlider that prints
    a ``plan:`` line and draws a figure; an empty cell and a harmless stderr line besides."""
    v4 = nbformat.v4
    notebook = v4.new_notebook(
        cells=[
            v4.new_markdown_cell("# A demo for the browser harness"),
            v4.new_code_cell("%matplotlib inline\nimport matplotlib.pyplot as plt\nimport ipywidgets as widgets"),
            v4.new_code_cell(DEMO_SOURCE),
            v4.new_code_cell(""),
            v4.new_code_cell("import sys\n\nprint('a warning, not an error', file=sys.stderr)"),
        ],
        metadata={"kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"}},
    )
    nbformat.write(notebook, path)


def _demo_line(mu: float) -> str:
    return f"plan: time = {2 * mu:.1f} s, P(success) = {1 / (1 + mu):.3f}"


def test_browser_harness_on_a_demo_notebook(lab_server_for, lab_page, tmp_path):
    notebook_dir = tmp_path / "served"
    notebook_dir.mkdir()
    _write_demo_notebook(notebook_dir / "demo.ipynb")
    page = lab_page(lab_server_for(notebook_dir))

    run = run_notebook_and_move_slider(page, "demo.ipynb", "μ", "plan:", screenshot_dir=tmp_path)

    assert run.value_before == 1.0
    assert run.before == _demo_line(1.0)
    assert run.value_after == pytest.approx(3.75)  # three quarters of 0..5, typed into the readout
    assert run.after == _demo_line(run.value_after)  # what the kernel computed from the moved slider


NOTEBOOK_06_PATH = REPO / NOTEBOOK_06


@pytest.mark.skipif(not NOTEBOOK_06_PATH.exists(), reason="notebook 06 not written yet")
def test_example_1_mu_slider_replans(lab_server_for, lab_page, tmp_path):
    committed = hashlib.sha256(NOTEBOOK_06_PATH.read_bytes()).hexdigest()
    page = lab_page(lab_server_for(REPO))

    # μ is on a log slider (rdkbook.course.widgets.mu_slider): type a value, not a fraction of the track, far
    # enough from the default 5 that the plan changes (the safest plans need μ of tens or more)
    run = run_notebook_and_move_slider(page, NOTEBOOK_06, "μ", "plan:", value=200.0, screenshot_dir=tmp_path)

    for line in (run.before, run.after):
        assert re.search(r"time\s*=\s*[-+\d.eE]+", line), f"no plan time in {line!r}"
        assert re.search(r"P\(success\)\s*=\s*[-+\d.eE]+", line), f"no success probability in {line!r}"
    assert run.after != run.before
    page.close()  # nothing is saved: autosave is off and the tab closes without saving
    assert hashlib.sha256(NOTEBOOK_06_PATH.read_bytes()).hexdigest() == committed, (
        "the browser run changed notebooks/06-example-1.ipynb on disk"
    )


# --------------------------------------------------------------------------------------------------
# The documentation site, as a reader's browser shows it


@contextlib.contextmanager
def static_server(folder: Path):
    """``python -m http.server`` on 127.0.0.1 serving ``folder``; yields its base URL."""
    port = _free_port()
    proc = subprocess.Popen(
        [sys.executable, "-m", "http.server", str(port), "--bind", "127.0.0.1", "--directory", str(folder)],
        stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + SERVER_START_TIMEOUT
        while True:
            if proc.poll() is not None:
                raise RuntimeError(f"http.server exited with {proc.returncode}")
            try:
                with urllib.request.urlopen(base + "/index.html", timeout=5) as response:  # noqa: S310 - 127.0.0.1
                    if response.status == 200:
                        break
            except (urllib.error.URLError, ConnectionError, TimeoutError):
                pass
            if time.monotonic() > deadline:
                raise RuntimeError(f"http.server did not answer within {SERVER_START_TIMEOUT} s")
            time.sleep(POLL)
        yield base
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


DOCS_NOTEBOOK = "notebooks/06-example-1"

#: What a figure looks like to the reader: every image of the notebook's outputs, loaded or not.
FIGURES_JS = """() => Array.from(document.querySelectorAll('div.body .cell_output img'),
    img => ({src: img.getAttribute('src'), complete: img.complete, width: img.naturalWidth}))"""


def test_the_docs_site_shows_a_notebook_with_its_figures(browser_context, docs_site):
    assert docs_site.returncode == 0, f"the documentation did not build:\n{docs_site.output[-3000:]}"
    title = nbformat.read(REPO / f"{DOCS_NOTEBOOK}.ipynb", as_version=4).cells[0].source.splitlines()[0]
    refused = []
    with static_server(docs_site.html) as base:

        def only_this_server(route):
            if route.request.url.startswith(base + "/"):
                route.continue_()
            else:
                refused.append(route.request.url)
                route.abort()

        page = browser_context.new_page()
        try:
            page.route("**/*", only_this_server)
            response = page.goto(f"{base}/{DOCS_NOTEBOOK}.html", wait_until="load", timeout=PAGE_TIMEOUT * 1000)
            assert response is not None and response.status == 200
            heading = page.locator("div.body h1").first.inner_text()
            figures = page.evaluate(FIGURES_JS)
        finally:
            page.close()
    assert heading.rstrip("¶").strip() == title.lstrip("# ").strip()
    assert len(figures) >= 2, f"{DOCS_NOTEBOOK}: {len(figures)} figures on the page"
    broken = [f["src"] for f in figures if not (f["complete"] and f["width"] > 0)]
    assert not broken, f"figures that did not load: {broken}"
    assert all("mathjax" in url for url in refused), f"the page asks for more than MathJax elsewhere: {refused}"

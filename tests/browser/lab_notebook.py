"""LabNotebook: one notebook open in JupyterLab, driven as a user would.

Opens ``/lab/workspaces/<unique>/tree/<path>?reset`` (a fresh workspace, so
no old tabs or "Select Kernel" dialog), runs all cells from the Run menu's
command, waits on conditions (kernel idle, every code cell executed), reads
error outputs from the notebook model, and executes small snippets in the
notebook's kernel (``kernel.requestExecute`` through ``window.jupyterapp``,
which ``--LabApp.expose_app_in_browser`` provides) without adding cells.
"""
from __future__ import annotations

import json
import uuid

from .kernel_probe import KERNEL_PROBE

OPEN_TIMEOUT_MS = 300_000   # hang guards (a wait ends when its state holds), long enough at load 15
RUN_TIMEOUT_MS = 600_000

# The notebook panel showing ``path`` (JupyterLab's main area).
_PANEL_JS = """
(path) => window.jupyterapp && window.jupyterapp.shell
           && Array.from(window.jupyterapp.shell.widgets('main'))
                   .find(w => w.context && w.context.path === path && w.content && w.sessionContext)
"""

_KERNEL_IDLE_JS = f"""
(path) => {{
  const panel = ({_PANEL_JS})(path);
  const kernel = panel && panel.sessionContext.session && panel.sessionContext.session.kernel;
  return Boolean(kernel && kernel.status === 'idle' && kernel.connectionStatus === 'connected'
                 && panel.context.isReady);
}}
"""

_ALL_EXECUTED_JS = f"""
(path) => {{
  const panel = ({_PANEL_JS})(path);
  const kernel = panel.sessionContext.session.kernel;
  const code = panel.content.widgets.filter(c => c.model.type === 'code');
  return kernel.status === 'idle' && code.every(c => c.model.executionCount !== null);
}}
"""

_ERROR_OUTPUTS_JS = f"""
(path) => {{
  const panel = ({_PANEL_JS})(path);
  const errors = [];
  panel.content.widgets.forEach((cell, i) => {{
    if (cell.model.type !== 'code') return;
    for (const output of cell.model.outputs.toJSON())
      if (output.output_type === 'error') errors.push(`cell ${{i}}: ${{output.ename}}: ${{output.evalue}}`);
  }});
  return errors;
}}
"""

_EXECUTE_JS = f"""
async ([path, code]) => {{
  const panel = ({_PANEL_JS})(path);
  const kernel = panel.sessionContext.session.kernel;
  const future = kernel.requestExecute({{code, silent: false, store_history: false}});
  let stdout = '', error = null;
  future.onIOPub = (msg) => {{
    const type = msg.header.msg_type;
    if (type === 'stream') stdout += msg.content.text;
    if (type === 'error') error = msg.content.ename + ': ' + msg.content.evalue;
  }};
  await future.done;
  return {{stdout, error}};
}}
"""


# Remember when the kernel was last busy (its status comes with every message it handles).
_WATCH_BUSY_JS = f"""
(path) => {{
  const kernel = ({_PANEL_JS})(path).sessionContext.session.kernel;
  if (window.__kinWatched === kernel) return;
  window.__kinWatched = kernel;
  window.__kinLastBusy = performance.now();
  kernel.statusChanged.connect((_, status) => {{
    if (status !== 'idle') window.__kinLastBusy = performance.now();
  }});
}}
"""

_QUIET_JS = f"""
([path, quietMs]) => {{
  const kernel = ({_PANEL_JS})(path).sessionContext.session.kernel;
  if (kernel.status !== 'idle') window.__kinLastBusy = performance.now();
  return performance.now() - window.__kinLastBusy >= quietMs;
}}
"""


class KernelError(AssertionError):
    pass


class LabNotebook:
    """A notebook at ``path`` (relative to the server's root) in ``page``."""

    def __init__(self, page, server, path: str):
        self.page, self.server, self.path = page, server, path

    def open(self):
        """Load Lab on this notebook and wait until its kernel is idle."""
        workspace = f"test-{uuid.uuid4().hex[:8]}"
        self.page.goto(self.server.url(f"lab/workspaces/{workspace}/tree/{self.path}", reset=True))
        self.page.wait_for_function(_KERNEL_IDLE_JS, arg=self.path, timeout=OPEN_TIMEOUT_MS,
                                    polling=250)

    def run_all_cells(self):
        """Run > Run All Cells, and wait until every code cell has run and the kernel is idle.

        The command's promise is not awaited in the page (that hung); the
        wait is on the cells' execution counts instead.
        """
        self.page.evaluate("() => { window.jupyterapp.commands.execute('notebook:run-all-cells'); }")
        self.page.wait_for_function(_ALL_EXECUTED_JS, arg=self.path, timeout=RUN_TIMEOUT_MS,
                                    polling=250)

    def error_outputs(self) -> list[str]:
        """``'cell i: Name: message'`` for every error output in the notebook."""
        return self.page.evaluate(_ERROR_OUTPUTS_JS, self.path)

    def execute(self, code: str) -> str:
        """Run ``code`` in the notebook's kernel (not as a cell); its stdout.

        Raises KernelError if the code raised.
        """
        result = self.page.evaluate(_EXECUTE_JS, [self.path, code])
        if result["error"]:
            raise KernelError(f"kernel: {result['error']}\n(code: {code[:200]})")
        return result["stdout"]

    def probe(self, index=None) -> list[dict]:
        """The views' state from the kernel (see kernel_probe._kin_probe)."""
        out = self.execute(KERNEL_PROBE + f"\n_kin_probe({index!r})\n")
        return json.loads(out.strip().splitlines()[-1])

    def wait_kernel_quiet(self, seconds=1.0, timeout_ms=180_000):
        """Wait until the kernel has been idle for ``seconds`` (no request, comm
        message included, handled in that time): widget events have settled."""
        self.page.evaluate(_WATCH_BUSY_JS, self.path)
        self.page.wait_for_function(_QUIET_JS, arg=[self.path, 1000 * seconds],
                                    timeout=timeout_ms, polling=100)

    def shutdown_kernel(self):
        """``DELETE /api/kernels/<id>`` of this notebook's kernel (kernels outlive the page)."""
        kernel_id = self.page.evaluate(
            f"(path) => {{ const p = ({_PANEL_JS})(path); "
            "const s = p && p.sessionContext.session; return s && s.kernel ? s.kernel.id : null; }",
            self.path)
        if kernel_id:
            self.server.api("DELETE", f"api/kernels/{kernel_id}")

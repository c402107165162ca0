"""Ctrl-C during ``robustyaw report --jobs 2``: exit status 130, one line, no traceback.

SIGINT is sent to the whole process group (as a terminal's Ctrl-C is: the worker
processes receive it too) at moments chosen by the run's own progress lines on stderr,
never by sleeping: while the first analysis runs, while analyses run in the worker
processes, and while the documents are rendered. The command is the real CLI
(``robustyaw.cli.main``) on a small box with the costly analyses skipped.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

_DRIVER = """
import sys
import robustyaw.study as study
real = study.run_study
skip = ("paper", "witness", "checks", "time_varying", "time_varying_region", "finite_burn")
study.run_study = lambda sc, **kw: real(sc, **{**kw, "skip": skip})
from robustyaw.cli import main
sys.exit(main(sys.argv[1:]))
"""

_SCENARIO = """
name = "interrupt test box"
tau1 = [0.002, 0.02]
tau2 = [0.01, 0.03]
zeta = [0.45, 0.6]
t = [0.35, 0.65]
kp_range = [0.0, 40.0]
kd_range = [0.0, 2.5]
"""


def _as_in_a_terminal() -> None:
    """In the child before exec: SIGINT at its default, as for a terminal's foreground
    job. A process started in the background by a non-interactive shell inherits SIGINT
    ignored (POSIX), and Python then never raises KeyboardInterrupt: without this the
    test would depend on how pytest itself was started."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _interrupt_when(trigger: str, tmp_path: Path) -> tuple[int, list[str], list[str]]:
    """Run the report, send SIGINT to its process group when a stderr line starts with
    ``trigger``; return the exit status, the lines before the signal and those after."""
    sc = tmp_path / "box.toml"
    sc.write_text(_SCENARIO)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    cmd = [sys.executable, "-c", _DRIVER, "report", "--fast", "--jobs", "2",
           "--scenario", str(sc), "--out", str(tmp_path / "out")]
    proc = subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=env, start_new_session=True,
                            preexec_fn=_as_in_a_terminal)
    before = []
    try:
        for line in proc.stderr:        # blocks until the run itself writes a line
            before.append(line.rstrip("\n"))
            if line.startswith(trigger):
                os.killpg(proc.pid, signal.SIGINT)
                break
        else:
            pytest.fail(f"the run ended before {trigger!r}: {before}")
        _, rest = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    return proc.returncode, before, rest.splitlines()


def _check(code: int, before: list[str], after: list[str]) -> None:
    text = "\n".join(before + after)
    assert code == 130, text
    assert "Traceback" not in text and "KeyboardInterrupt" not in text, text
    # progress lines may still land between the trigger and the signal; then one line
    extra = [x for x in after if not (x.startswith("robustyaw: ") and "elapsed]" in x)]
    assert extra == ["robustyaw: error: interrupted"], text


def test_ctrl_c_while_analyses_run_in_the_workers(tmp_path):
    """After the region (in this process), the design and the witness run in workers."""
    _check(*_interrupt_when("robustyaw: region done", tmp_path))


@pytest.mark.slow
@pytest.mark.parametrize("trigger", ["robustyaw: design done", "robustyaw: rendering"])
def test_ctrl_c_at_later_moments(trigger, tmp_path):
    _check(*_interrupt_when(trigger, tmp_path))

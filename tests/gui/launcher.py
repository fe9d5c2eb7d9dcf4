# SPDX-License-Identifier: GPL-3.0-or-later
"""Run a GUI session script in FreeCAD's real GUI under Xvfb, read its results.json (see
session_support.py) and hand a test the checks of one step."""

import json
import os
import shutil
import sys

from kinematics.process_group import ProcessGroupTimeout, run_in_group

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))


def _first_display():
    """Where xvfb-run -a starts looking for a free X display: 100 apart per pytest-xdist
    worker (gw0 99, gw1 199, ...), so that two workers starting a session at the same moment
    cannot pick the same one."""
    worker = os.environ.get("PYTEST_XDIST_WORKER", "gw0")
    number = int(worker[2:]) if worker[2:].isdigit() else 0
    return 99 + 100 * number


def run_session(script, out, env=None, user_cfg=None, timeout=900, screen="1600x1200x24"):
    """Run tests/gui/`script` with RL_GUI_OUT=out (and `env`), FreeCAD's user.cfg at
    `user_cfg` when given; return its results dict.  Fails when no results were written.
    A session still running after `timeout` seconds (a hang: sessions take 0.5-4 min) is
    killed with its whole process group (xvfb-run, Xvfb and FreeCAD)."""
    assert shutil.which("xvfb-run"), "xvfb-run is missing (make test installs it)"
    full_env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    full_env.update(RL_GUI_OUT=str(out), RL_GUI_TESTS=HERE, QTWEBENGINE_DISABLE_SANDBOX="1")
    full_env.update({k: str(v) for k, v in (env or {}).items()})
    command = ["xvfb-run", "-a", "-n", str(_first_display()), "-s", f"-screen 0 {screen}",
               "freecad"]
    if user_cfg is not None:
        command += ["-u", str(user_cfg)]
    try:
        _, output = run_in_group(command + [os.path.join(HERE, script)], env=full_env,
                                 timeout=timeout)
    except ProcessGroupTimeout as stopped:
        output = f"{stopped.output}\n[{stopped}]"
    results_file = os.path.join(str(out), "results.json")
    assert os.path.exists(results_file), \
        f"FreeCAD GUI wrote no results:\n{output}"
    with open(results_file, encoding="utf-8") as fh:
        return json.load(fh)


def step_checks(results, step):
    """The checks a session recorded for `step`; fails when the step did not finish or left
    a task panel open."""
    assert step in results["steps"], f"step {step} did not finish: {results['errors']}"
    found = results["checks"][step]
    assert not found.get("dialog_left_open"), f"{step} left a task panel open"
    return found


def keep_screenshots(results):
    """Copy the session's screenshots to build/screenshots (the README's pictures come
    from there)."""
    folder = os.path.join(REPO, "build", "screenshots")
    os.makedirs(folder, exist_ok=True)
    for path in results.get("screenshots", {}):
        if os.path.exists(path):
            shutil.copy(path, folder)


def save_mechanism_file(path, example="bennett"):
    """Write the paper's Bennett (Eq. 2) or 6R (Eq. 5) mechanism file to `path`."""
    import sys
    sys.path.insert(0, os.path.join(REPO, "examples"))
    import paper
    mechanism = paper.bennett_mechanism() if example == "bennett" else paper.six_r_mechanism()
    mechanism.save(str(path))
    return path

# SPDX-License-Identifier: GPL-3.0-or-later
"""Project-wide pytest rules: a skipped test is a failure (FreeCAD must really run), and the
slowest test modules are handed out first.

`make test` runs pytest-xdist with two workers and `--dist loadscope`: a module stays on one
worker (with its module fixtures and its FreeCAD GUI session), and the workers take modules
in collection order, so the slowest go first and the two workers finish close together.
Within a module nothing is reordered."""

#: The slowest modules, slowest first (a run on 2 cores: benchmarks/README.md).
SLOWEST_FIRST = (
    "tests/gui/test_gui.py",
    "tests/freecad/test_clearance_doc.py",
    "tests/freecad/test_printability.py",
    "tests/freecad/test_print_ready.py",
    "tests/freecad/test_synthesis.py",
    "tests/gui/test_animation_export.py",
    "tests/gui/test_synthesis_gui.py",
    "tests/gui/test_help_preferences.py",
)


def pytest_collection_modifyitems(config, items):
    rank = {path: k for k, path in enumerate(SLOWEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.nodeid.split("::")[0], len(rank)))


def pytest_sessionfinish(session, exitstatus):
    reporter = session.config.pluginmanager.get_plugin("terminalreporter")
    skipped = reporter.stats.get("skipped", []) if reporter else []
    if skipped:
        reporter.write_line(f"ERROR: {len(skipped)} test(s) skipped; skipped tests count as "
                            "failures in this project", red=True)
        session.exitstatus = 1

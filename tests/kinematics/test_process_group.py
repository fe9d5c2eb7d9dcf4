# SPDX-License-Identifier: GPL-3.0-or-later
"""kinematics.process_group: output as it comes, quiet spells reported, and no process of
the group left behind on exit, timeout or interruption."""

import os
import sys
import time

import pytest

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(
    __file__)))))

from kinematics.process_group import (ProcessGroupTimeout, kill_group,  # noqa: E402
                                      run_in_group)


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # a zombie (exited, not yet reaped by its new parent) counts as gone
    with open(f"/proc/{pid}/stat", encoding="utf-8") as fh:
        return fh.read().split(")")[-1].split()[0] != "Z"


def _gone_soon(pid, seconds=5.0):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if not _alive(pid):
            return True
        time.sleep(0.05)
    return False


def test_lines_come_as_printed_with_the_exit_status():
    seen = []
    code, output = run_in_group(
        [sys.executable, "-c", "import sys; print('one'); print('two', file=sys.stderr); "
                               "sys.exit(3)"], on_line=seen.append)
    assert code == 3
    assert sorted(seen) == ["one", "two"] and output.splitlines() == seen


def test_quiet_spells_are_reported():
    quiet = []
    code, _ = run_in_group([sys.executable, "-c", "import time; time.sleep(1.2); print('x')"],
                           quiet_after=0.3, on_quiet=quiet.append)
    assert code == 0
    assert len(quiet) >= 2 and all(0.2 < q < 1.5 for q in quiet)


def _leaves_a_child(seconds):
    """A command that starts a grandchild (its pid on the first line) and sleeps."""
    return [sys.executable, "-c",
            "import subprocess, sys, time\n"
            "child = subprocess.Popen(['sleep', '60'], stdout=subprocess.DEVNULL)\n"
            "print(child.pid, flush=True)\n"
            f"time.sleep({seconds})\n"]


def test_a_timeout_kills_the_whole_group():
    pids = []
    with pytest.raises(ProcessGroupTimeout) as caught:
        run_in_group(_leaves_a_child(60), timeout=1.0, on_line=pids.append)
    assert "more than 1 s" in str(caught.value)
    assert caught.value.output.splitlines() == pids
    assert _gone_soon(int(pids[0]))


def test_a_normal_exit_ends_what_the_command_left_behind():
    """The command exits at once and leaves its grandchild (holding the output pipe): the
    call still returns, and the grandchild is killed."""
    pids = []
    start = time.monotonic()
    code, _ = run_in_group(_leaves_a_child(0), on_line=pids.append)
    assert code == 0 and time.monotonic() - start < 10
    assert _gone_soon(int(pids[0]))


def test_an_interruption_kills_the_whole_group():
    pids = []

    def interrupt(line):
        pids.append(line)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_in_group(_leaves_a_child(60), on_line=interrupt)
    assert _gone_soon(int(pids[0]))


def test_kill_group_of_a_group_that_is_gone_raises_nothing():
    code, _ = run_in_group([sys.executable, "-c", "pass"])
    assert code == 0
    assert kill_group(2 ** 22 + 12345) is None             # no such process group

# SPDX-License-Identifier: GPL-3.0-or-later
"""Run a child process in a process group of its own, and never leave any of it behind.

A program such as `xvfb-run freecad ...` starts children of its own (Xvfb, FreeCAD); killing
the program alone leaves them running.  run_in_group starts the command as the leader of a
new session (its own process group), reads its output line by line as it comes, and on
every way out -- normal exit, timeout, Ctrl-C or any other exception -- kills the whole
group (SIGKILL), so that nothing it started outlives the call.
"""

import os
import queue
import signal
import subprocess
import threading
import time


#: How often (s) run_in_group looks at the clock and the process while it prints nothing.
POLL = 0.25
#: How long (s) after the command's exit run_in_group still reads output that processes it
#: started may print, before it kills them.
EXIT_GRACE = 1.0


class ProcessGroupTimeout(Exception):
    """The command ran longer than its timeout; its process group was killed.  `output`
    holds what it printed until then."""

    def __init__(self, message, output):
        super().__init__(message)
        self.output = output


def kill_group(pid):
    """SIGKILL every process in the process group `pid` (no error if none is left)."""
    try:
        os.killpg(pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def run_in_group(command, env=None, timeout=None, on_line=None, quiet_after=None,
                 on_quiet=None, cwd=None):
    """Run `command` (a list; in folder `cwd` if given) in a process group of its own;
    return (returncode, output).

    Standard output and error are read together, line by line, as the command prints them:
    on_line(line) (without the newline) for each.  When the command prints nothing for
    `quiet_after` seconds, on_quiet(seconds since it started) is called (and again after
    each further quiet spell).  timeout (s, None: none): after it the group is killed and
    ProcessGroupTimeout raised.  The group is killed on every way out, so that processes
    the command started and left behind (an Xvfb whose parent died) end too."""
    process = subprocess.Popen(command, env=env, cwd=cwd, stdin=subprocess.DEVNULL,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                               errors="replace", start_new_session=True)
    lines = queue.Queue()

    def read():
        for line in process.stdout:
            lines.put(line.rstrip("\n"))
        lines.put(None)

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    output = []
    start = last = time.monotonic()
    exited_at = None
    try:
        while True:
            try:
                line = lines.get(timeout=POLL)
            except queue.Empty:
                now = time.monotonic()
                if process.poll() is not None:
                    # exited, but something it started may hold the pipe open: stop
                    # reading a little after the exit
                    exited_at = exited_at or now
                    if now - exited_at >= EXIT_GRACE:
                        break
                if timeout is not None and now - start >= timeout:
                    raise ProcessGroupTimeout(
                        f"{os.path.basename(command[0])} ran for more than {timeout:g} s "
                        f"and was stopped (its whole process group)", "\n".join(output))
                if quiet_after is not None and now - last >= quiet_after:
                    last = now
                    if on_quiet is not None:
                        on_quiet(now - start)
                continue
            if line is None:
                break
            last = time.monotonic()
            output.append(line)
            if on_line is not None:
                on_line(line)
        return process.wait(), "\n".join(output)
    finally:
        kill_group(process.pid)
        process.wait()
        reader.join(timeout=EXIT_GRACE)     # the group's end closed the pipe's writers
        if not reader.is_alive():
            process.stdout.close()

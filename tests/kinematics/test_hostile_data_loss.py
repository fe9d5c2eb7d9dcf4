# SPDX-License-Identifier: GPL-3.0-or-later
"""Bad input and failures that used to lose data: every write is atomic (temporary file in
the same folder, fsync, os.replace), so a failed or concurrent save leaves a complete file.  (Issue 11.)"""

import json
import os

import pytest
import sympy

from kinematics import RationalMechanism

T = sympy.Symbol("t")


def test_save_replaces_the_file_atomically(bennett, tmp_path, monkeypatch):
    """A save that fails half-way (here: after 100 bytes) leaves the old file as it was,
    and no temporary file behind."""
    path = tmp_path / "m.json"
    bennett.save(path)
    good = path.read_bytes()

    real_open = open

    class HalfWriter:
        """A file that takes 100 bytes, then fails as a full disk does."""

        def __init__(self, handle):
            self.handle = handle

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.handle.close()

        def write(self, text):
            self.handle.write(text[:100])
            raise OSError(28, "No space left on device")

    def failing_open(file, mode="r", *args, **kwargs):
        handle = real_open(file, mode, *args, **kwargs)
        return HalfWriter(handle) if "w" in mode else handle
    monkeypatch.setattr("builtins.open", failing_open)
    with pytest.raises(OSError, match="m.json.*No space left"):
        bennett.save(path)
    monkeypatch.undo()
    assert path.read_bytes() == good
    assert os.listdir(tmp_path) == ["m.json"]
    assert RationalMechanism.from_saved_file(path).to_dict() == bennett.to_dict()


def test_failed_serialisation_keeps_the_old_file(bennett, tmp_path, monkeypatch):
    path = tmp_path / "m.json"
    bennett.save(path)
    good = path.read_bytes()
    monkeypatch.setattr(RationalMechanism, "to_dict", lambda self: {"x": object()})
    with pytest.raises(TypeError):
        bennett.save(path)
    assert path.read_bytes() == good


def test_save_into_a_missing_folder_names_the_path(bennett, tmp_path):
    target = tmp_path / "no such folder" / "m.json"
    with pytest.raises(OSError, match="no such folder"):
        bennett.save(target)
    blocker = tmp_path / "a file"
    blocker.write_text("x")
    with pytest.raises(OSError, match="a file"):
        bennett.save(blocker / "m.json")


_WRITER = """
import sys
sys.path[:0] = {paths!r}
from kinematics import RationalMechanism
mechanism = RationalMechanism.from_saved_file(sys.argv[1])
for _ in range({rounds}):
    mechanism.save(sys.argv[2])
"""

_READER = """
import json, sys
sys.path[:0] = {paths!r}
from kinematics import RationalMechanism
seen = set()
for _ in range({rounds}):
    seen.add(json.dumps(RationalMechanism.from_saved_file(sys.argv[1]).to_dict(),
                        sort_keys=True))
print(len(seen))
for s in seen:
    print(s)
"""


def test_concurrent_saves_and_loads_never_see_a_partial_file(bennett, tmp_path):
    """Two processes save two different mechanisms to one path while a third loads it a
    few hundred times: every load gives one of the two complete files."""
    import subprocess
    import sys
    other = RationalMechanism.from_dict(bennett.to_dict())
    other.set_connection_points(bennett.connection_points * 0.5)
    sources = [tmp_path / "a.json", tmp_path / "b.json"]
    bennett.save(sources[0])
    other.save(sources[1])
    target = tmp_path / "shared.json"
    bennett.save(target)
    paths = [p for p in sys.path if p]
    rounds = 300
    writers = [subprocess.Popen([sys.executable, "-c", _WRITER.format(paths=paths,
                                                                       rounds=rounds),
                                 str(src), str(target)]) for src in sources]
    reader = subprocess.run([sys.executable, "-c", _READER.format(paths=paths, rounds=rounds),
                             str(target)], capture_output=True, text=True, timeout=300)
    for w in writers:
        assert w.wait(timeout=300) == 0
    assert reader.returncode == 0, reader.stderr
    lines = reader.stdout.splitlines()
    expected = {json.dumps(m.to_dict(), sort_keys=True) for m in (bennett, other)}
    assert set(lines[1:]) <= expected and int(lines[0]) >= 1
    assert sorted(os.listdir(tmp_path)) == ["a.json", "b.json", "shared.json"]


def test_round_trip_through_unicode_and_spaces_in_paths(bennett, tmp_path):
    folder = tmp_path / "Mechanismen für den Drucker" / "ünïcödé ✓"
    folder.mkdir(parents=True)
    path = folder / "Bennett Ⅱ.json"
    bennett.save(path)
    again = RationalMechanism.from_saved_file(path)
    assert again.to_dict() == bennett.to_dict()
    assert os.listdir(folder) == ["Bennett Ⅱ.json"]


def test_written_files_get_the_usual_permissions_and_replaced_ones_keep_theirs(tmp_path):
    from kinematics.atomic_file import write_atomically

    def write(text):
        return lambda tmp: open(tmp, "w", encoding="utf-8").write(text)
    old_umask = os.umask(0o027)
    try:
        new = tmp_path / "new.txt"
        write_atomically(new, write("a"))
        assert new.stat().st_mode & 0o777 == 0o640          # 0666 less the umask
        kept = tmp_path / "kept.txt"
        kept.write_text("old")
        os.chmod(kept, 0o604)
        write_atomically(kept, write("b"))
        assert kept.read_text() == "b" and kept.stat().st_mode & 0o777 == 0o604
    finally:
        os.umask(old_umask)

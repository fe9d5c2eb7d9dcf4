# SPDX-License-Identifier: GPL-3.0-or-later
"""Issue 13, item 1, headless: export_animation needs FreeCAD's GUI and says so (and how to
run it under Xvfb); bad arguments are refused with a message naming them, before anything
is rendered; nothing is written, an old file stays as it was.  The frame angles and GIF
delays.  (The export itself is tested in the GUI: tests/gui/test_animation_export.py.)"""

import math

import pytest

import FreeCAD as App

import freecad_rl
from freecad_rl import animation

OLD = b"an old animation"


@pytest.fixture(scope="module")
def bennett_doc(bennett):
    """One Bennett document for the module (nothing here changes it)."""
    doc = App.newDocument("RLAnimationHeadless")
    freecad_rl.make_mechanism(bennett, doc, scale=200.0)
    yield doc
    App.closeDocument(doc.Name)


@pytest.fixture
def old_file(tmp_path):
    path = tmp_path / "bennett.gif"
    path.write_bytes(OLD)
    return path


def assert_untouched(folder, old_file=None):
    names = sorted(p.name for p in folder.iterdir())
    assert names == ([old_file.name] if old_file else []), names
    if old_file is not None:
        assert old_file.read_bytes() == OLD


def test_the_gui_is_running_nowhere_here():
    assert not App.GuiUp


@pytest.mark.parametrize("name", ["bennett.gif", "bennett.mp4", "BENNETT.GIF"])
def test_headless_export_is_refused_naming_the_gui_and_xvfb(bennett_doc, tmp_path, name):
    motion = bennett_doc.getObject("Motion")
    angle, undo = float(motion.Angle), bennett_doc.UndoCount
    with pytest.raises(RuntimeError) as info:
        animation.export_animation(bennett_doc, tmp_path / name, frames=12, size=(64, 48))
    text = str(info.value)
    assert "needs FreeCAD's GUI" in text and "xvfb-run freecad" in text
    assert_untouched(tmp_path)
    assert float(motion.Angle) == angle and bennett_doc.UndoCount == undo


def test_headless_refusal_keeps_an_old_file(bennett_doc, tmp_path, old_file):
    with pytest.raises(RuntimeError, match="needs FreeCAD's GUI"):
        animation.export_animation(bennett_doc, old_file)
    assert_untouched(tmp_path, old_file)


def test_the_macro_api_exports_it():
    assert freecad_rl.export_animation is animation.export_animation


BAD = [
    ({"frames": 0}, "number of frames"),
    ({"frames": -5}, "number of frames"),
    ({"frames": 1}, "number of frames"),
    ({"frames": 3601}, "3600"),
    ({"frames": 12.5}, "whole number"),
    ({"frames": float("nan")}, "whole number"),
    ({"frames": True}, "whole number"),
    ({"frames": "120"}, "whole number"),
    ({"fps": 0}, "frames per second"),
    ({"fps": -30}, "frames per second"),
    ({"fps": float("nan")}, "finite number"),
    ({"fps": float("inf")}, "finite number"),
    ({"fps": 51}, "50"),                        # a GIF: at most 50
    ({"fps": "30"}, "finite number"),
    ({"size": (0, 600)}, "width"),
    ({"size": (800, -600)}, "height"),
    ({"size": (4097, 600)}, "4096"),
    ({"size": (800, 10 ** 9)}, "4096"),
    ({"size": (800.0, 600)}, "whole number"),
    ({"size": (800, float("nan"))}, "whole number"),
    ({"size": (800,)}, "(width, height)"),
    ({"size": "800x600"}, "(width, height)"),
    ({"size": None}, "(width, height)"),
    ({"frames": 3600, "size": (4096, 4096)}, "million pixels"),
    ({"view": "Sideways"}, "Isometric"),
    ({"view": 3}, "unknown view"),
    ({"progress": "yes"}, "progress"),
]


@pytest.mark.parametrize("kwargs, words", BAD, ids=[str(k) for k, _ in BAD])
def test_bad_arguments_are_refused_with_a_message(bennett_doc, tmp_path, old_file, kwargs,
                                                  words):
    with pytest.raises(ValueError) as info:
        animation.export_animation(bennett_doc, old_file, **kwargs)
    assert words in str(info.value)
    assert_untouched(tmp_path, old_file)


@pytest.mark.parametrize("name", ["bennett.avi", "bennett.png", "bennett", "bennett.gif.tmp"])
def test_unknown_extensions_are_refused_naming_the_supported_ones(bennett_doc, tmp_path,
                                                                  name):
    with pytest.raises(ValueError) as info:
        animation.export_animation(bennett_doc, tmp_path / name)
    text = str(info.value)
    assert ".gif" in text and ".mp4" in text and name in text
    assert_untouched(tmp_path)


@pytest.mark.parametrize("path", [None, "", 42])
def test_a_path_that_is_no_file_name_is_refused(bennett_doc, path):
    with pytest.raises(ValueError, match="file name"):
        animation.export_animation(bennett_doc, path)


def test_mp4_needs_even_sizes_and_allows_more_frames_per_second(bennett_doc, tmp_path):
    with pytest.raises(ValueError, match="even width and height"):
        animation.export_animation(bennett_doc, tmp_path / "a.mp4", size=(801, 600))
    with pytest.raises(ValueError, match="frames per second"):
        animation.export_animation(bennett_doc, tmp_path / "a.mp4", fps=121)
    # accepted arguments: refused only for want of the GUI
    for kwargs in ({"fps": 60}, {"size": (800, 600), "frames": 3600}):
        with pytest.raises(RuntimeError, match="needs FreeCAD's GUI"):
            animation.export_animation(bennett_doc, tmp_path / "a.mp4", **kwargs)
    assert_untouched(tmp_path)


def test_standard_views_are_known_in_any_case(bennett_doc, tmp_path):
    for view in ("Isometric", "isometric", " FRONT ", "Top", "Right"):
        with pytest.raises(RuntimeError, match="needs FreeCAD's GUI"):
            animation.export_animation(bennett_doc, tmp_path / "a.gif", view=view)
    assert animation.check_animation_arguments(tmp_path / "a.gif", view=" front ")[5] == \
        "Front"
    assert animation.check_animation_arguments(tmp_path / "a.gif", view="fitted")[5] == \
        animation.FITTED_VIEW


def test_a_missing_or_unwritable_folder_is_an_oserror_naming_the_path(bennett_doc, tmp_path):
    path = tmp_path / "no such folder" / "a.gif"
    with pytest.raises(OSError) as info:
        animation.export_animation(bennett_doc, path)
    assert str(path) in str(info.value) and "does not exist" in str(info.value)
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(OSError, match="not a folder"):
        animation.export_animation(bennett_doc, blocker / "a.gif")


def test_standard_view_orientations_are_unit_quaternions():
    for name, q in animation.STANDARD_VIEWS.items():
        assert math.isclose(sum(c * c for c in q), 1.0, abs_tol=1e-5), name


def test_frame_angles_cover_one_turn_without_repeating_the_first():
    angles = animation.frame_angles(120)
    assert len(angles) == 120 and angles[0] == 0.0 and angles[1] == 3.0
    assert angles[-1] == 357.0


@pytest.mark.parametrize("frames, fps", [(120, 30), (24, 24), (7, 50), (3600, 1), (100, 45),
                                         (13, 17.5)])
def test_gif_delays_average_the_frame_rate(frames, fps):
    delays = animation.gif_durations(frames, fps)
    assert len(delays) == frames
    assert all(d % 10 == 0 and d >= 20 for d in delays)      # whole hundredths, >= 20 ms
    assert all(abs(d - 1000 / fps) < 10 for d in delays)
    assert abs(sum(delays) - 1000 * frames / fps) <= 5       # the cycle lasts frames / fps

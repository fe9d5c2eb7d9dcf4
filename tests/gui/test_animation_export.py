# SPDX-License-Identifier: GPL-3.0-or-later
"""Issue 13 in FreeCAD's real GUI under Xvfb: export_animation writes GIF and MP4 files of
one cycle (frame count, size, loop, frame rate; the mechanism moves between frames), leaves
the mechanism, the 3D view and the undo history as they were, refuses bad input and stale
documents, cancels without leaving a file; the Export animation panel, the Tool path as
BSpline and Tool frames as placements commands, and the Animate panel's joint-angle plot.
The session is animation_session.py; the files are decoded here (Pillow, ffprobe)."""

import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image, ImageSequence

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from launcher import (keep_screenshots, run_session, save_mechanism_file,  # noqa: E402
                      step_checks)

STEPS = ["setup", "gif_small", "gif_selection", "gif_default", "gif_standard_view", "mp4",
         "bad_arguments", "cancel", "export_panel", "geometry_commands", "animate_panel",
         "animate_document_closed", "menu_and_toolbar", "done"]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("animation")
    mechanism = save_mechanism_file(out / "bennett.json", "bennett")
    results = run_session("animation_session.py", out, env={"RL_GUI_MECHANISM": mechanism},
                          user_cfg=out / "user.cfg")
    results["out"] = str(out)
    keep_screenshots(results)
    return results


def gif_frames(path):
    """(frames as RGB arrays, their durations in ms, the file's loop count)."""
    with Image.open(path) as image:
        assert image.format == "GIF"
        loop = image.info.get("loop")
        frames, durations = [], []
        for frame in ImageSequence.Iterator(image):
            durations.append(frame.info["duration"])
            frames.append(np.asarray(frame.convert("RGB"), dtype=np.int16))
    return frames, durations, loop


def changed_fraction(a, b):
    """Fraction of the pixels that differ between two frames."""
    return float(np.mean(np.any(a != b, axis=2)))


def assert_moves(frames):
    """The mechanism moves: the first and the last frame differ from the middle one, and
    no frame is blank."""
    middle = frames[len(frames) // 2]
    assert changed_fraction(frames[0], middle) > 0.003
    assert changed_fraction(frames[-1], middle) > 0.003
    for frame in (frames[0], middle, frames[-1]):
        assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 20


def ffprobe(path):
    probe = shutil.which("ffprobe")
    assert probe, "ffprobe is missing (tools/setup.sh installs ffmpeg)"
    text = subprocess.run([probe, "-v", "error", "-count_frames", "-select_streams", "v:0",
                           "-show_entries", "stream=codec_name,pix_fmt,width,height,"
                           "nb_read_frames,r_frame_rate", "-of", "json", path],
                          capture_output=True, text=True, check=True).stdout
    return json.loads(text)["streams"][0]


def test_no_errors_in_session(run):
    assert run["errors"] == []
    assert run["steps"] == STEPS


def test_small_gif_has_the_frames_size_loop_and_rate(run):
    c = step_checks(run, "gif_small")
    frames, durations, loop = gif_frames(c["path"])
    assert len(frames) == 24
    assert all(f.shape == (240, 320, 3) for f in frames)
    assert loop == 0                                      # loops forever
    # GIF delays are whole hundredths of a second: 1000 / 30 ms on average, cycle 0.8 s
    assert all(abs(d - 1000 / 30) < 10 for d in durations)
    assert abs(sum(durations) - 24 * 1000 / 30) <= 10
    assert_moves(frames)


def test_small_gif_leaves_everything_as_it_was(run):
    c = step_checks(run, "gif_small")
    assert c["unchanged"] == {k: True for k in ("angle", "undo", "redo", "camera",
                                                "picture_method", "placements")}
    assert c["angle_after"] == 37.0
    assert c["files_in_folder"] == ["small.gif"]           # no temporary file left
    # progress: 0 before the first step, then one call per step up to the total
    total = c["progress_last"][1]
    assert c["progress_first"] == [0, total] and c["progress_last"] == [total, total]
    assert total >= 24 and c["progress_monotone"] is True


def test_a_selected_link_is_not_highlighted_in_the_animation(run):
    c = step_checks(run, "gif_selection")
    plain, selected = (gif_frames(path)[0] for path in c["files"])
    assert len(plain) == len(selected) == 3
    for a, b in zip(plain, selected):
        assert changed_fraction(a, b) < 0.002
    assert c["selection_after"] == [c["link"]]


def test_default_gif_120_frames_800x600(run):
    """The default export's file (its time is benchmarks/bench_animation.py's business)."""
    c = step_checks(run, "gif_default")
    frames, durations, loop = gif_frames(c["path"])
    assert len(frames) == 120 and loop == 0
    assert all(f.shape == (600, 800, 3) for f in frames)
    assert abs(sum(durations) - 4000) <= 10                # 120 frames at 30 fps
    assert_moves(frames)
    assert all(c["unchanged"].values()), c["unchanged"]


def moving_span(frames):
    """The largest share of the frame's width or height that what moves over the cycle
    spans."""
    moved = np.zeros(frames[0].shape[:2], dtype=bool)
    for frame in frames[1:]:
        moved |= np.any(np.abs(frame - frames[0]) > 30, axis=2)
    rows, cols = np.nonzero(moved)
    height, width = moved.shape
    return max((rows.max() - rows.min()) / height, (cols.max() - cols.min()) / width)


def test_a_standard_view_is_fitted_and_the_view_restored(run):
    c = step_checks(run, "gif_standard_view")
    iso, _, _ = gif_frames(c["path"])
    front, _, _ = gif_frames(c["front_path"])
    fitted, _, _ = gif_frames(c["fitted_path"])
    assert len(iso) == len(front) == len(fitted) == 12
    assert changed_fraction(iso[0], front[0]) > 0.01      # another direction
    assert_moves(iso)
    assert_moves(fitted)
    # fitted: what moves over the cycle spans most of the frame's width or height
    assert moving_span(iso) > 0.6
    # the 3D view's own direction (Front), fitted: more of the frame than the view as it is
    assert moving_span(fitted) > 0.6
    assert moving_span(fitted) > moving_span(front) + 0.05
    assert all(c["unchanged"].values()), c["unchanged"]   # the camera is back to Front


def test_mp4_is_h264_with_the_frames_and_size(run):
    c = step_checks(run, "mp4")
    small = ffprobe(c["path"])
    assert small["codec_name"] == "h264" and small["pix_fmt"] == "yuv420p"
    assert (small["width"], small["height"]) == (320, 240)
    assert int(small["nb_read_frames"]) == 24 and small["r_frame_rate"] == "24/1"
    default = ffprobe(c["default_path"])
    assert (default["width"], default["height"], int(default["nb_read_frames"])) == \
        (800, 600, 120)
    assert default["r_frame_rate"] == "30/1"
    assert c["progress_last"][0] == c["progress_last"][1]
    assert all(c["unchanged"].values()), c["unchanged"]


def test_bad_arguments_and_stale_documents_are_refused(run):
    c = step_checks(run, "bad_arguments")
    for name in ("extension_avi", "extension_none"):
        kind, text = c[name]
        assert kind == "ValueError" and ".gif" in text and ".mp4" in text, text
    assert c["frames_zero"][0] == "ValueError" and "frames" in c["frames_zero"][1]
    assert c["fps_nan"][0] == "ValueError" and "frames per second" in c["fps_nan"][1]
    assert c["size_huge"][0] == "ValueError" and "4096" in c["size_huge"][1]
    assert c["odd_mp4"][0] == "ValueError" and "even" in c["odd_mp4"][1]
    assert c["view_unknown"][0] == "ValueError" and "Isometric" in c["view_unknown"][1]
    assert c["stale"][0] == "ValueError" and "incomplete or out of date" in c["stale"][1]
    assert "was deleted" in c["stale"][1]
    assert c["foreign_motion"][0] == "ValueError" and "is not in document" in \
        c["foreign_motion"][1]
    assert c["closed"][0] == "ValueError" and "open FreeCAD document" in c["closed"][1]
    assert c["old_file_intact"] is True
    assert c["files"] == []
    assert all(c["unchanged"].values()), c["unchanged"]


def test_cancel_leaves_no_file_and_the_old_one_intact(run):
    c = step_checks(run, "cancel")
    for name in ("gif_over_old", "gif_new", "mp4_new"):
        assert c[name] == ["RuntimeError", "cancelled"], c[name]
        assert c[name + "_calls"] == 10               # it stopped at the first False
    assert c["gif_over_old_exists"] is True and c["old_file_intact"] is True
    assert c["gif_new_exists"] is False and c["mp4_new_exists"] is False
    assert c["temporary_files"] == []
    assert all(c["unchanged"].values()), c["unchanged"]


def test_export_panel_ok_writes_the_file(run):
    c = step_checks(run, "export_panel")
    assert c["is_active"] is True and c["panel"] == "AnimationExportPanel"
    assert c["dialog_open"] is True
    # the default view: the 3D view's direction, fitted to the cycle
    assert c["defaults"] == [f"{c['label']}.gif", 120, 30, 800, 600, "Fitted"]
    assert c["ok"] is True and c["closed"] is True
    frames, _, loop = gif_frames(c["ok_result"])
    assert len(frames) == 12 and frames[0].shape == (120, 160, 3) and loop == 0
    assert c["ok_progress"][0] == c["ok_progress"][1] and c["ok_progress"][2] >= 12
    assert all(c["unchanged"].values()), c["unchanged"]
    assert c["reject"] is True and c["reject_file"] is False


def test_ok_right_after_export_only_closes(run):
    """Export, then OK with the same settings: one render (progress_calls unchanged by OK,
    the file not written again); with a setting changed, OK exports again."""
    c = step_checks(run, "export_panel")
    exported, written, ok, no_render, written_after, closed = c["export_then_ok"]
    assert exported and ok and no_render and closed and written_after == written
    assert c["export_change_ok"] == [True, True, True, True]


def test_export_panel_errors_and_cancel_are_said_in_its_status(run):
    c = step_checks(run, "export_panel")
    assert c["bad_accept"] is False and c["bad_still_open"] is True
    kind, text = c["bad_status"]
    assert kind == "error" and ".gif" in text and ".mp4" in text
    assert c["cancel_result"] is None and c["cancel_file"] is False
    kind, text = c["cancel_status"]
    assert kind == "error" and "cancelled" in text
    assert 0 < c["cancel_calls"] < 60
    assert c["messages"] == []                       # no message box, no traceback


def test_tool_path_and_pose_frame_commands_are_one_undo_step_each(run):
    c = step_checks(run, "geometry_commands")
    type_id, shape_type, curve_type, closed = c["curve"]
    assert shape_type in ("Edge", "Wire") and curve_type == "BSplineCurve" and closed
    assert c["curve_undo_steps"] == 1
    assert c["curve_after_undo"] is False and c["new_after_curve_undo"] == []
    label, count, labels = c["poses"]
    assert label == "Tool frames" and count == 6 and len(set(labels)) == 6
    assert c["poses_undo_steps"] == 1 and c["new_after_poses_undo"] == []
    assert c["dialog_default"] == [12] and c["dialog_frames"] == 4
    assert c["messages"] == []


def test_animate_panel_plot_and_cursor(run):
    c = step_checks(run, "animate_panel")
    assert c["speed"] == 150.0                       # the user's preference
    assert c["plot_note"] == "" and c["has_plot"] is True
    assert c["joint_lines"] == [f"joint {j}" for j in range(4)]
    assert c["cursor_start"] == [37.0, 37.0]
    assert c["cursor_moved"] == [123.0, 123.0]
    assert c["cursor_slider"] == 250.0
    cursor, angle = c["cursor_after_play"]
    assert cursor == angle != 250.0
    assert min(c["canvas_size"]) > 100
    assert c["angle_after_reject"] == 37.0


def test_animate_panel_cursor_is_drawn_where_the_angle_is(run):
    """What the canvas shows: the cursor's column at the angle, none where it was; moving
    it draws no full plot again."""
    c = step_checks(run, "animate_panel")
    for name in ("cursor_pixels_start", "cursor_pixels_new", "cursor_pixels_after_play"):
        found, rows = c[name]
        assert found >= 0.8 * rows, (name, found, rows)
    found, rows = c["cursor_pixels_old"]
    assert found <= 0.1 * rows, (found, rows)
    assert c["full_draws_after_move"] == 0 and c["full_draws_after_play"] == 0
    assert c["same_lines"] is True
    move_ms, draw_ms = c["plot_ms"]
    print(f"\ncursor move {move_ms} ms, full plot draw {draw_ms} ms")
    assert move_ms < draw_ms


def test_closing_the_document_while_animate_plays_closes_the_panel(run):
    c = step_checks(run, "animate_document_closed")
    assert c["playing_before"]
    assert not c["dialog_open_after"] and c["panel_closed"] and not c["timer_active_after"]
    assert c["reject_after"] is True
    assert c["raised"] == []


def test_commands_in_menu_and_toolbar_with_icons(run):
    c = step_checks(run, "menu_and_toolbar")
    for name in ("RL_ExportAnimation", "RL_ToolPathCurve", "RL_PoseFrames"):
        row = c[name]
        assert row["registered"] and row["icon_file"] and row["icon_loads"], name
        assert row["tooltip"] and row["toolbar"] == 1 and row["toolbar_icon"], name
        assert row["menu"] == 1 and row["active"], name
    assert len(set(c["mnemonics"])) == len(c["mnemonics"])   # no two Alt letters alike

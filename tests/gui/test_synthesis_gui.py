# SPDX-License-Identifier: GPL-3.0-or-later
"""Issue 14 in FreeCAD's real GUI under Xvfb: the paper's four Eq. 4 poses (25 mm per unit)
built as Pose objects with Add pose, Synthesis from poses over them, a pose dragged (its
Placement set as the Transform dragger sets it) and the Synthesis's preview following before
any recompute, the mechanism following on recompute; the Solution explorer (both families,
Best by, hover and click previews, Clearance, OK as one undo step, Cancel), its fit in a
1366 x 768 window, a 3-pose Synthesis, bad selections and the commands in the menu and the
toolbar.  The session is synthesis_session.py; lengths in mm, angles in degrees."""

import math
import os
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from launcher import REPO, keep_screenshots, run_session, step_checks  # noqa: E402
from png_reader import read_png  # noqa: E402

STEPS = ["setup", "add_poses", "synthesis_command", "drag_pose", "explorer_panel",
         "small_window", "three_poses", "bad_input", "menu_and_toolbar", "done"]
COMMANDS = ("RL_AddPose", "RL_Synthesis", "RL_SolutionExplorer")
#: The preview polyline's points are single-precision floats (Coin): mm.
FLOAT_TOL_MM = 1e-3
#: How close the sampled preview polyline (241 points over the cycle) passes by a point of
#: the exact path: a fraction of the nearest chord's length (a chord over a turn of delta
#: radians strays about delta / 8 of its length from the arc).
CHORD_FRACTION = 0.1
#: Tool frame against a pose: mm and degrees (the kinematics is exact to ~1e-9 of the scale).
POSE_TOL_MM = 1e-5
POSE_TOL_DEG = 1e-6


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("synthesis")
    results = run_session("synthesis_session.py", out, env={
        "RL_GUI_EXAMPLES": os.path.join(REPO, "examples", "paper_examples.json")},
        user_cfg=out / "user.cfg")
    keep_screenshots(results)
    return results


def assert_reaches_poses(reached):
    """Every pose k >= 1: the tool frame at pose k's parameter is pose k."""
    for k, (mm, deg) in reached.items():
        assert mm < POSE_TOL_MM and deg < POSE_TOL_DEG, (k, mm, deg)


def assert_preview_through_poses(found):
    """The preview (preview_check in the session) is the exact tool path of the poses as
    they are now, which reaches every pose, and its polyline passes by every pose origin."""
    assert found["count"] > 100
    assert found["exact"] is not None and found["exact"] < FLOAT_TOL_MM
    assert max(found["curve_at_poses"]) < 1e-9
    for k, (distance, chord) in enumerate(found["poses"]):
        assert distance < CHORD_FRACTION * chord + FLOAT_TOL_MM, (k, distance, chord)


def test_no_errors_in_session(run):
    assert run["errors"] == []
    assert run["steps"] == STEPS


def test_commands_need_poses_and_a_synthesis(run):
    c = step_checks(run, "setup")
    assert c["workbench"] == "RationalLinkagesWorkbench"
    assert c["inactive_without_poses"] == {"RL_AddPose": True, "RL_Synthesis": False,
                                           "RL_SolutionExplorer": False}
    assert step_checks(run, "add_poses")["active_with_poses"] == {
        "RL_AddPose": True, "RL_Synthesis": True, "RL_SolutionExplorer": False}
    assert step_checks(run, "synthesis_command")["explorer_active"] is True


def test_add_pose_at_the_origin_beside_the_last_and_at_placements(run):
    c = step_checks(run, "add_poses")
    assert c["first"] == [1, True, 1]                    # identity: Eq. 4's pose 1
    x, y, z, size = c["beside_offset"]
    assert (x, y, z) == (2 * size, 0.0, 0.0) and size > 0
    assert c["beside_label"] == "Pose 2" and c["beside_undone"] is True
    assert c["rest_undo_steps"] == 1 and c["selected_after"] is True
    assert c["group"] == ["Poses", ["Pose 1", "Pose 2", "Pose 3", "Pose 4"]]
    assert c["labels"] == ["Pose 1", "Pose 2", "Pose 3", "Pose 4"]
    assert c["indices"] == [1, 2, 3, 4]
    assert max(c["placement_errors"]) < 1e-9
    assert all(c["valid"])
    assert c["label_switch_hidden_shown"] == [-1, 0]     # the number hides with its Pose


def test_add_pose_takes_a_selected_objects_placement(run):
    mm, angle = step_checks(run, "bad_input")["at_box"]
    assert mm < 1e-9 and min(angle, 2 * math.pi - angle) < 1e-9


def test_synthesis_from_the_selected_poses_builds_the_6r(run):
    c = step_checks(run, "synthesis_command")
    label, is_valid, status = c["synthesis"]
    assert label == "Synthesis" and is_valid, status
    assert "6R" in status and "4 poses" in status
    assert c["pose_order"] is True
    exists, links, scale = c["motion"]
    assert exists and links == 6 and scale > 0
    assert c["family_lambda"] == [0, 0.0]
    assert c["undo_steps"] == 1
    assert c["document_errors"] == []
    assert_reaches_poses(c["tool_frame_at_pose"])


def test_dragged_pose_moves_the_preview_before_any_recompute(run):
    c = step_checks(run, "drag_pose")
    assert_preview_through_poses(c["preview_before"])
    assert c["origin_moved"] > 1.0                          # a real move of pose 2
    assert_preview_through_poses(c["preview_after"])        # all four current origins
    distance, chord = c["preview_after_old_origin"]         # no longer the old pose 2
    assert distance > 2 * CHORD_FRACTION * chord, (distance, chord)
    assert c["preview_changed"] is True
    assert c["mechanism_unchanged_before_recompute"] is True


def test_recompute_after_the_drag_reaches_the_new_pose(run):
    c = step_checks(run, "drag_pose")
    is_valid, status = c["valid_after_recompute"]
    assert is_valid, status
    assert c["mechanism_changed"] is True
    assert_reaches_poses(c["tool_frame_at_pose"])
    assert c["document_errors"] == []


def test_explorer_lists_both_families(run):
    c = step_checks(run, "explorer_panel")
    assert c["panel"] == ["SolutionExplorerPanel", True, True]
    kind, text = c["status"]
    assert kind == "ok" and "2 families" in text, text
    assert c["families"] == ["0", "1"]
    assert c["rows"] == c["table_size"] > 0
    assert c["rows_per_family"]["0"] > 0 and c["rows_per_family"]["1"] > 0
    assert c["samples_box"] == 40
    # lambda = 0 is a member of each family; the Synthesis's member is selected first
    assert c["lambda_zero_rows"]["0"] is not None and c["lambda_zero_rows"]["1"] is not None
    assert c["selected_start"] == [0, 0.0]
    assert c["size_texts_match"] is True
    note, has_plot, axes = c["plot"]
    assert note == "" and has_plot and axes == 4


def test_plot_draws_each_family_against_lambda(run):
    """Size, rotation and fairness: one line per family through all its (factorizable)
    members and the cursor at the selected member; clearance: points where computed."""
    c = step_checks(run, "explorer_panel")
    per_family = c["rows_per_family"]
    lines = c["plot_lines"]
    for axes in lines["axes"][:3]:
        assert axes == [["family 0", per_family["0"]], ["family 1", per_family["1"]],
                        ["cursor", 2]], axes
    assert lines["axes"][3] == [["cursor", 2]]
    assert lines["cursor_at_selected"] is True
    with_clearance = c["plot_lines_with_clearance"]
    family = c["best_size"][2]
    assert with_clearance["axes"][3] == [[f"family {family}", 1], ["cursor", 2]]
    assert with_clearance["cursor_at_selected"] is True


def test_best_by_size_is_no_larger_than_lambda_zero(run):
    c = step_checks(run, "explorer_panel")
    row, size, family, lam, smallest, text = c["best_size"]
    assert row is not None and text == "size"
    assert size == smallest
    for zero in c["lambda_zero_rows"].values():
        assert size <= float(zero[2]) + 0.05                 # the row's text has 0.1 mm
    assert c["best_preview"] < FLOAT_TOL_MM
    assert c["best_clearance_none"][0] is None and c["best_clearance_none"][1] is True
    assert c["best_clearance_none"][2] == "error"


def test_hover_and_click_preview_the_member(run):
    c = step_checks(run, "explorer_panel")
    row, to_expected, from_start = c["hover"]
    assert to_expected is not None and to_expected < FLOAT_TOL_MM
    assert from_start is None or from_start > 1.0            # another tool path
    assert c["hover_left"] is not None and c["hover_left"] < FLOAT_TOL_MM
    clicked, selected, to_expected = c["click"]
    assert selected == clicked and to_expected is not None and to_expected < FLOAT_TOL_MM


def test_clearance_of_the_selected_member_on_demand(run):
    c = step_checks(run, "explorer_panel")
    value, text, kind, status = c["clearance"]
    assert value is not None and math.isfinite(value)
    assert text == f"{value:.3f}" and f"clearance {value:.3f} mm" in status
    assert kind == "ok"
    best, computed = c["best_clearance"]
    assert best == computed                                  # the only one computed


def test_ok_builds_the_chosen_member_in_one_undo_step(run):
    c = step_checks(run, "explorer_panel")
    _, size, family, lam, _, _ = c["best_size"]
    assert c["ok"] is True and c["closed"] is True
    new_family, new_lam, is_valid, status = c["after_ok"]
    assert [new_family, new_lam] == [family, lam] and is_valid, status
    assert c["undo_steps"] == 1
    assert abs(c["mechanism_size"] - size) < 1e-6 * size
    assert_reaches_poses(c["tool_frame_at_pose"])
    assert_preview_through_poses(c["preview_after_ok"])
    assert c["document_errors"] == [] and c["messages"] == []


def test_explore_again_keeps_the_selection_near(run):
    c = step_checks(run, "explorer_panel")
    count, family, again_family, lam, again_lam, nearest = c["explore_again"]
    assert count == 10     # samples = members, shared by the two families
    assert again_family == family and abs(again_lam - lam) == nearest


def test_cancel_changes_nothing(run):
    c = step_checks(run, "explorer_panel")
    assert c["cancel"] == [True, True]
    assert_preview_through_poses(c["preview_after_cancel"])  # the Synthesis's own path


def test_panel_fits_a_small_window(run):
    c = step_checks(run, "small_window")
    assert c["window"] == [1366, 768, True]
    assert c["status_in_sight"] and c["selection_status_in_sight"]
    assert c["ok_in_sight"] and c["help_in_sight"]
    assert c["enter_kept_open"] is True
    assert c["help_sections"] == ["solution-explorer"]


def test_help_page_has_the_sections(run):
    with open(os.path.join(REPO, "docs", "help", "index.html"), encoding="utf-8") as fh:
        page = fh.read()
    for anchor in ("pose", "synthesis", "solution-explorer"):
        assert f'id="{anchor}"' in page and f'href="#{anchor}"' in page, anchor


def test_three_poses_have_nothing_to_explore(run):
    c = step_checks(run, "three_poses")
    is_valid, links, poses = c["synthesis"]
    assert is_valid and links == 4 and poses == 3
    for k, mm in c["tool_frame_at_pose"].items():
        assert mm < 1e-6, (k, mm)
    name, no_table, text, has_close, no_ok = c["panel"]
    assert name == "SolutionExplorerPanel" and no_table
    assert "unique Bennett" in text and "nothing to explore" in text
    assert has_close and no_ok
    assert c["messages"] == [] and c["reject"] is True


def test_bad_selections_give_a_message_not_a_traceback(run):
    c = step_checks(run, "bad_input")
    refused, said = c["one_selected"]
    assert refused and len(said) == 1
    kind, title, text = said[0]
    assert kind == "error" and title == "Synthesis from poses" and "2, 3 or 4" in text
    assert "Traceback" not in text
    refused, said = c["same_pose"]
    assert refused and len(said) == 1 and said[0][0] == "error"
    assert "same pose" in said[0][2] and "Traceback" not in said[0][2]
    assert c["same_pose_unchanged"] == [True, 0]
    active, refused, said = c["explorer_without_synthesis"]
    assert active is False and refused and len(said) == 1 and "Synthesis" in said[0][2]
    active, refused, said = c["synthesis_without_poses"]
    assert active is False and refused and len(said) == 1 and "2, 3 or 4" in said[0][2]
    assert c["dialog_open"] is False


def test_commands_in_menu_and_toolbar_with_icons(run):
    c = step_checks(run, "menu_and_toolbar")
    for name in COMMANDS:
        row = c[name]
        assert row["registered"] and row["icon_file"] and row["icon_loads"], name
        assert row["tooltip"] and row["toolbar"] == 1 and row["toolbar_icon"], name
        assert row["menu"] == 1, name
    assert c["separate_group"] is True
    assert len(set(c["mnemonics"])) == len(c["mnemonics"])   # no two Alt letters alike


def test_solution_explorer_screenshot(run):
    """The docs' picture: the panel, and the 3D view with the best member's tool path drawn
    in the preview's colour."""
    c = step_checks(run, "explorer_panel")
    path = next(p for p in run["screenshots"] if p.endswith("solution_explorer_panel.png"))
    width, height, pixels = read_png(path)
    assert width >= 1000 and height >= 700
    stats = run["screenshots"][path]
    assert stats["colors"] > 200 and stats["dark_samples"] > 100
    left, rgb = c["shot_view_left"], tuple(c["preview_rgb"])
    in_view = sum(1 for k, pixel in enumerate(pixels) if k % width > left and pixel == rgb)
    assert in_view > 200, in_view

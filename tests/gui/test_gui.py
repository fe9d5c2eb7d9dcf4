# SPDX-License-Identifier: GPL-3.0-or-later
"""FreeCAD's real GUI under Xvfb: the workbench activates; every command is registered (menu,
toolbar, icon, tooltip), inactive without a document/mechanism and active with one; every
task panel opens, OK builds or keeps the change as one undo step, Cancel leaves the document
as it was; the animation runs on its timer; screenshots are decoded here and must not be
blank.  The session itself is gui_session.py (run by FreeCAD)."""

import json
import os
import sys

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from launcher import (REPO, keep_screenshots, run_session, save_mechanism_file,  # noqa: E402
                      step_checks)
from png_reader import read_png  # noqa: E402


@pytest.fixture(scope="module")
def gui_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("gui")
    mechanism_file = save_mechanism_file(out / "bennett.json")
    results = run_session("gui_session.py", out, env={
        "RL_GUI_MECHANISM": mechanism_file,
        "RL_GUI_EXAMPLES": os.path.join(REPO, "examples", "paper_examples.json")})
    keep_screenshots(results)
    return results



STEPS = ["activate", "inactive_without_document", "open_and_save", "polynomial_panel",
         "poses_panel", "animate_panel", "collision_panel", "collision_free_command",
         "physical_model_panel", "dynamics_panel", "export_command", "export_panel", "run_command",
         "two_mechanisms", "panels_in_a_small_window", "final_states", "done"]
COMMANDS = ["RL_OpenMechanism", "RL_SaveMechanism", "RL_NewFromPolynomial", "RL_NewFromPoses",
            "RL_Animate", "RL_CollisionCheck", "RL_MakeCollisionFree", "RL_EditPhysicalModel",
            "RL_DynamicsStudy", "RL_Export", "RL_ExportAnimation", "RL_ToolPathCurve",
            "RL_PoseFrames", "RL_AddPose", "RL_Synthesis", "RL_SolutionExplorer"]
#: Active only where the document has Pose objects / a Synthesis feature.
SYNTHESIS_COMMANDS = ("RL_Synthesis", "RL_SolutionExplorer")
PANEL_COMMANDS = ["RL_NewFromPolynomial", "RL_NewFromPoses", "RL_Animate",
                  "RL_CollisionCheck", "RL_MakeCollisionFree", "RL_EditPhysicalModel",
                  "RL_Export"]


BENNETT_PARTS = [f"Link{i}" for i in range(4)] + [f"Pin{j}" for j in range(4)]
# every pair of printed parts but a pin and the link that carries it (pin j: link j-1)
BENNETT_PAIRS = sorted((a, b) for a in BENNETT_PARTS for b in BENNETT_PARTS if a < b
                       and (a, b) not in {tuple(sorted((f"Link{(j - 1) % 4}", f"Pin{j}")))
                                          for j in range(4)})
# printed: each link of the paper designs in two halves (kinematics.bodies.SplitLayout)
BENNETT_PRINTED = ([f"Link{i}{half}" for i in range(4) for half in "ab"]
                   + [f"Pin{j}" for j in range(4)])
PRINT_FILES = sorted([f"{part}.{ext}" for part in BENNETT_PRINTED for ext in ("stl", "step")]
                     + ["plate_1.3mf", "parts.csv", "parts.txt", "design.csv"])
#: The lap screws and nuts that join the halves: two of each per link.
LAP_HARDWARE = 8


def test_no_errors_in_session(gui_run):
    assert gui_run["errors"] == []
    assert gui_run["steps"] == STEPS


def test_workbench_activates(gui_run):
    assert gui_run["active_workbench"] == "RationalLinkagesWorkbench"


def test_every_command_registered_with_menu_toolbar_icon_tooltip(gui_run):
    assert sorted(gui_run["commands"]) == sorted(COMMANDS)
    assert all(gui_run["commands"].values())
    c = step_checks(gui_run, "activate")
    for name, res in c["resources"].items():
        assert res == {"icon": True, "menu_text": True, "tooltip": True}, name
    assert c["toolbar_has_all"] is True
    assert c["menu_has_all"] is True


def test_menu_entries_have_accelerators(gui_run):
    """Each menu entry has one Alt + letter (the & in MenuText), no two the same."""
    c = step_checks(gui_run, "activate")
    texts = c["menu_texts"]
    assert all(t.count("&") == 1 and t[t.index("&") + 1].isalpha() for t in texts), texts
    letters = [t[t.index("&") + 1].lower() for t in texts]
    assert len(set(letters)) == len(letters)
    assert sorted(m.lower() for m in c["menu_mnemonics"]) == \
        sorted(f"alt+{letter}" for letter in letters)


def test_new_mechanism_commands_make_a_document(gui_run):
    c = step_checks(gui_run, "inactive_without_document")
    for name, panel in (("RL_NewFromPolynomial", "PolynomialPanel"),
                        ("RL_NewFromPoses", "PosesPanel")):
        assert c[f"{name}_without_document"] == [panel, True, 1]
    assert c["built_in_new_document"] is True
    # with an empty document open, both panels build into it (no second document)
    for name in ("RL_NewFromPolynomial", "RL_NewFromPoses"):
        assert c[f"{name}_into_empty_document"] == [True, True, 1], name


def test_is_active_without_and_with_a_mechanism(gui_run):
    c = step_checks(gui_run, "inactive_without_document")
    # opening a file and the new mechanisms need no document (they make one)
    new = ("RL_OpenMechanism", "RL_NewFromPolynomial", "RL_NewFromPoses", "RL_AddPose")
    assert c["no_document"] == {name: name in new for name in COMMANDS}
    assert c["empty_document"] == {name: name in new for name in COMMANDS}
    # a mechanism without Pose objects or a Synthesis: all but the synthesis commands
    expected = {n: n not in SYNTHESIS_COMMANDS for n in COMMANDS}
    assert step_checks(gui_run, "open_and_save")["with_mechanism"] == expected
    final = step_checks(gui_run, "final_states")
    assert final["with_mechanism"] == expected
    # while a task panel is open, no other panel (or export) can start
    assert all(not final["while_panel_open"][n] for n in PANEL_COMMANDS)
    assert final["document_errors"] == []


def test_open_builds_the_full_mechanism_and_save_writes_it(gui_run):
    c = step_checks(gui_run, "open_and_save")
    assert gui_run["opened"] is True
    assert c["opened_into_active_document"] is True
    for label in ("Design", "Assembly", "Motion", "Link0", "Link1", "Link2", "Link3",
                  "JointAxes", "ToolPath", "ToolFrame"):
        assert label in c["labels"]
    assert c["undo_steps"] == 1
    assert os.path.exists(gui_run["view_provider_icon"])
    assert gui_run["save_active_without_model"] is False
    assert gui_run["save_active_with_model"] is True
    assert gui_run["saved"] is True and c["saved_joints"] == 4
    assert c["line_model_save_active"] is True and c["line_model_saved"] is True
    assert c["bad_file_result"] is None
    assert c["bad_file_message"] is True
    assert c["bad_file_nothing_created"] is True
    assert any(m[1] == "Open mechanism file" and "not a valid mechanism file" in m[2]
               for m in gui_run["messages"])


def test_polynomial_panel(gui_run):
    c = step_checks(gui_run, "polynomial_panel")
    assert c["dialog_open"] is True
    assert all(not c["is_active_while_open"][n] for n in PANEL_COMMANDS)
    # off the Study quadric: shown before building, OK refuses, nothing is lost
    assert "Study quadric: NO" in c["bad_status"]
    assert c["bad_accept"] is False and c["bad_accept_message"] is True
    assert c["bad_kept_text"] is True and c["bad_still_open"] is True
    assert c["syntax_status"].startswith("Cannot read the polynomials")
    assert "Study quadric: yes" in c["good_status"]
    assert "Factorization: 4 joints" in c["good_status"] and c["good_ok"] is True
    assert c["reject"] is True and c["closed_after_reject"] is True
    assert c["cancel_unchanged"] == [] and c["cancel_undo_steps"] == 0
    # nothing typed yet: a hint, not an error; OK says what to do, the panel stays
    text, kind = c["empty_status"]
    assert kind == "hint" and "p0..p7" in text and "zero polynomial" not in text
    assert c["empty_accept"] is False and c["empty_still_open"] is True
    assert [m[2] for m in c["empty_accept_message"]] == ["Type the polynomials p0..p7 first."]
    assert c["table_filled"] is True and c["table_ok"] is True
    assert c["bad_table"] is False and c["bad_table_message"] is True
    assert c["bad_table_kept_fields"] is True
    assert c["accept"] is True and c["closed_after_accept"] is True
    assert c["built_links"] == 4 and c["built_in_document"] is True
    assert c["accept_undo_steps"] == 1 and c["undo_removes_all"] is True


def test_poses_panel(gui_run):
    c = step_checks(gui_run, "poses_panel")
    # four selected Placements (the paper's Eq. 4 poses, 100 mm per unit)
    assert c["from_selection_ok"] is True
    assert c["families"] == 2
    assert "Factorization: 6 joints" in c["status"]
    assert c["preview_shown"] is True
    assert c["through_placements_max_error"] < 1e-4  # mm (and rotation-matrix entries)
    assert c["other_family"] is True
    assert c["lam_equal_parameter"] is False
    # lam at a pose's parameter: no such member (degenerate); said, nothing previewed
    assert c["lam_equal_parameter_status"].startswith("No motion: ")
    assert c["lam_equal_parameter_preview"] is False
    assert c["back_to_default"] is True
    assert c["reject"] is True and c["preview_removed"] is True
    assert c["cancel_unchanged"] == [] and c["cancel_undo_steps"] == 0
    assert c["bad_accept"] is False and c["bad_message"] is True and c["bad_kept_text"] is True
    assert c["bad_message_text"].startswith("No motion: pose 1: a pose needs 8 Study "
                                            "parameters p0..p7, got 4")


def test_poses_panel_hint_and_numbering(gui_run):
    """An empty panel shows a hint; poses are numbered from 1 (the panel's lines) in what
    the panel says, the kinematics' own messages (from 0) included."""
    c = step_checks(gui_run, "poses_panel")
    text, kind = c["empty_status"]
    assert kind == "hint" and "2, 3 or 4 poses" in text and "got 0" not in text
    assert c["empty_preview"] is False
    # poses rounded to 10 digits: refused, the projection offered with its size, then fine
    refused, offered, text, said = c["rounded_poses"]
    assert refused is True and offered is True, said
    assert "off the Study quadric" in said and "relative residual" in said
    assert "largest relative correction" in text and "e-1" in text
    moved, built, still_offered, status = c["projected"]
    assert moved is True and built is True and still_offered is False
    assert "Projected onto the Study quadric: pose" in status
    joints, status, shown = c["two_poses"]
    assert joints == 4 and shown is True
    assert "Bennett 4R" in status and "Two poses:" in status and "the same every time" in status
    n = c["numbering"]
    assert n["zero_primal"] == ["No motion: pose 2 has zero primal part: not a rigid motion",
                                "error"]
    assert n["short_line"][0] == ("No motion: pose 3: a pose needs 8 Study parameters "
                                  "p0..p7, got 4")
    assert n["blank_lines"][0] == n["short_line"][0]  # the third pose, on the fourth line
    assert n["same_pose"][1] == "error"
    for status, _ in n.values():
        assert "pose 0" not in status and "poses 0" not in status and "line" not in status
    assert c["family_texts"] and all("poses 2-4 at t = " in t for t in c["family_texts"])
    assert c["typed_ok"] is True and c["accept"] is True
    assert c["preview_removed_after_accept"] is True
    assert c["built_links"] == 6 and c["accept_undo_steps"] == 1


def test_animate_panel(gui_run):
    c = step_checks(gui_run, "animate_panel")
    assert c["dialog_open"] is True
    assert c["initial_status"][1] == "hint"
    # Return / Enter in the Angle and Speed boxes: the value is taken, the panel stays open
    assert c["enter_default_buttons"] >= 1
    assert c["enter_angle"] == [75.0, True, True]
    assert c["enter_speed"] == [120.0, True, True]
    assert c["go_to_nothing"] == [None, "Select an object with a Placement first."]
    distance, angle, status = c["go_to_selection"]
    assert distance < 1e-9 and abs(angle - 200.0) < 1e-6
    assert status.startswith("The tool frame reaches that pose at 200.00")
    assert c["slider_moves"] is True and c["slider_drag"] == 120.0
    assert c["playing"] is True and c["paused"] is True
    # the timer moved the mechanism on its own, forwards
    angles = c["angles_while_playing"]
    assert c["angle_changes"] is True and angles[-1] > angles[0]
    assert c["no_loop_stops_at_360"] is True
    assert c["loop_wraps"] == 80.0  # 350 + 180 deg/s x 0.5 s, wrapped
    assert c["reject"] is True and c["cancel_restores_angle"] == 10.0
    assert c["cancel_unchanged"] == [] and c["cancel_undo_steps"] == 0
    assert c["accept"] is True and c["accept_keeps_angle"] == 50.0
    assert c["accept_undo_steps"] == 1 and c["undo_restores_angle"] == 10.0


def test_animation_frame_cost_is_recorded(gui_run):
    """The GUI run measures the cost per frame (printed; speed itself is judged by
    benchmarks/bench_frames.py, not by a timed test)."""
    timings = gui_run["timings"]
    for key in ("bennett_frame_ms", "six_r_frame_ms"):
        assert timings[key] > 0
    print(f"[frame cost in the GUI] Bennett {timings['bennett_frame_ms']:.1f} ms, "
          f"6R {timings['six_r_frame_ms']:.1f} ms")


def test_collision_panel(gui_run):
    c = step_checks(gui_run, "collision_panel")
    assert c["records"] > 0 and c["list_items"] == c["records"]
    assert "collision(s)" in c["summary"] and "contact" not in c["summary"]
    assert "\N{DEGREE SIGN}" in c["first_item"] and "links" in c["first_item"]
    assert c["angle_moved"] is True and c["click_moves"] is True
    assert c["selected"] == c["expected_selection"] and len(c["selected"]) >= 2
    assert c["reject"] is True
    assert c["cancel_unchanged"] == [] and c["cancel_undo_steps"] == 0
    assert c["selection_cleared"] is True
    assert c["accept"] is True and c["accept_keeps_angle"] is True
    assert c["accept_undo_steps"] == 1


def assert_clearance_shown(c, prefix, collision_free):
    """The certified clearance part of the Collision check panel (see clearance_checks in
    gui_session.py)."""
    p = prefix
    assert c[p + "clearance_shown"] is True
    # the four links and four pins of the Bennett: one row per pair, as the report says
    assert c[p + "pairs"] == len(BENNETT_PAIRS) and c[p + "pair_rows"] == len(BENNETT_PAIRS)
    assert c[p + "rows_match"] is True
    assert sorted(tuple(sorted(parts)) for parts in c[p + "pair_parts"]) == BENNETT_PAIRS
    assert "certified lower bound" in c[p + "clearance_status"]
    assert c[p + "lower_bound"] <= c[p + "min_clearance"] + 1e-9
    assert c[p + "collision_free"] is collision_free
    assert any(c[p + "intervals_listed"]) is not collision_free
    # the plot: the sampled minimum over the cycle and the margin line
    assert c[p + "plot"] is True
    assert c[p + "plot_points"] == 360
    assert c[p + "plot_margin"] and all(v == c[p + "margin"] == 1.0
                                        for v in c[p + "plot_margin"])
    assert c[p + "plot_min"] >= c[p + "lower_bound"] - 1e-9
    assert c[p + "canvas_visible"] is True and c[p + "canvas_colors"] > 20
    # a click on a pair: the mechanism at its angle, its two links selected
    assert c[p + "pair_click_angle"] is True
    assert c[p + "pair_selected"] == c[p + "pair_expected"]


def test_collision_panel_shows_the_certified_clearance(gui_run):
    c = step_checks(gui_run, "collision_panel")
    assert_clearance_shown(c, "", collision_free=False)  # the session's mechanism collides
    assert c["lower_bound"] < 0
    # the table grows into the task view (1600 x 1200): eight rows or more in sight (9 on
    # FreeCAD 1.0, 11 on 0.20; it had room for 2), the panel reaching down to the task
    # view's bottom, and nothing to scroll
    assert c["pair_rows_in_sight"] >= min(8, c["pairs"]), c["pair_rows_in_sight"]
    assert c["task_view_scrolls"] == 0
    # the panel's bottom near the task view's: on FreeCAD 0.20; on 1.0 the gap measured
    # 101-143 px in some runs and under 80 in others (known, open: see the closing note)
    if tuple(c["freecad_version"]) < (1, 0):
        assert c["panel_bottom_gap"] < 80, (c["panel_bottom_gap"], c["fit_state"])


def test_make_collision_free_command(gui_run):
    """On the paper's Bennett (Eq. 2) at 200 mm per unit, which collides as built."""
    c = step_checks(gui_run, "collision_free_command")
    assert c["scale"] == 200.0 and c["initial_collision_free"] is False
    assert c["active_with_mechanism"] is True
    assert c["opened"] == "CollisionFreePanel" and c["dialog_open"] is True
    assert all(not c["is_active_while_open"][n] for n in PANEL_COMMANDS)
    assert c["initial_status"].startswith("Current design: ")
    assert c["margin_default"] == 1.0
    # Enter in the margin box takes the value and does not close the panel
    assert c["enter_default_buttons"] >= 1
    assert c["enter_keeps_open"] is True and c["enter_takes_value"] == 1.5
    assert c["enter_undo_steps"] == 0
    # Cancel while the search runs: it stops, the panel stays, the cells are unchanged
    assert c["cancel_seen"]["running"] is True and c["cancel_seen"]["progress_calls"] > 0
    assert c["cancel_seen"]["reject"] is False
    # Run and Cancel stay where they were when the job starts (a click aimed at Cancel
    # hits it)
    assert c["cancel_seen"]["buttons_running"] == c["buttons_before_run"]
    assert c["cancel_result"] is None and "cancelled" in c["cancel_status"]
    assert c["cancel_still_open"] is True and c["cancel_not_running"] is True
    assert c["cancel_cells_unchanged"] is True and c["cancel_unchanged"] == []
    assert c["cancel_undo_steps"] == 0
    # no design: the message (no traceback) and the panel stays open
    assert c["error_result"] is None and c["error_still_open"] is True
    assert [m[:2] for m in c["error_message"]] == [["error", "Make collision-free"]]
    assert "no collision-free design" in c["error_message"][0][2]
    assert "Traceback" not in c["error_message"][0][2]
    assert c["error_undo_steps"] == 0
    # the search: certified collision-free with the margin, exactly one undo step
    assert c["result"] == "CollisionFreeDesign"
    assert c["progress_calls"] > 0 and c["progress_bar"] == [1000, 1000]
    assert c["report_collision_free"] is True and c["report_lower_bound"] >= 1.0
    assert c["design_lower_bound"] >= 1.0
    assert abs(c["panel_lower_bound"] - c["report_lower_bound"]) < 1e-9
    assert c["status"].startswith("New design: ") and "collision-free" in c["status"]
    assert c["pairs"] == len(BENNETT_PAIRS) and c["pair_rows"] == len(BENNETT_PAIRS)
    assert c["pair_rows_match"] is True
    assert c["undo_steps"] == 1 and c["undo_names"] == ["Make collision-free"]
    assert c["changed_cells"] and c["document_valid"] is True
    assert c["close"] is True and c["closed"] is True and c["close_keeps_design"] is True
    # the Collision check panel on the new design: every pair keeps the margin
    assert_clearance_shown(c, "check_", collision_free=True)
    assert c["check_lower_bound"] >= 1.0
    assert c["check_undo_steps"] == 1
    # undo puts the previous Design cells (and mechanism data) back
    assert c["undo_restores_cells"] is True and c["undo_restores_data"] is True
    assert c["after_undo_valid"] is True


def test_physical_model_panel(gui_run):
    c = step_checks(gui_run, "physical_model_panel")
    assert c["rows"] == 4
    assert "collision" in c["initial_status"]
    assert c["cell_changed"] == 6.0 and c["link_changed"] is True
    assert c["status_ok_type"] is True
    # dragging a slider: the physical model's status follows while the mouse button is
    # held; the cells (and links) stay, even at rest, until it is let go
    drag = c["drag"]
    assert drag["pressed"] is True and drag["still_down"] is True
    assert drag["status_live"] is True  # the physical model's status at once
    assert drag["moved_by_mm"] != 0 and drag["cell_while_held"] == 0
    assert drag["released_applied"] is True
    # the slider moves by exactly 2 mm; the spin box shows it to its 2 decimals
    assert c["slider_applied"] == 2.0 and abs(c["slider_spin_follows"] - 2.0) <= 0.005
    assert c["reject"] is True
    assert c["cancel_unchanged"] == [] and c["cancel_undo_steps"] == 0
    assert c["cancel_mechanism_data"] is True
    # a value that breaks two links: the status names them, OK refuses, Cancel repairs
    assert c["invalid_links"] == ["Link0", "Link1"]
    assert "too short" in c["invalid_status"]
    # the joints by their numbers: joint 1 is link 0's second joint and link 1's first
    assert "joint 1" in c["invalid_status"] and "joint i" not in c["invalid_status"]
    assert c["invalid_accept"] is False and c["invalid_message"] is True
    assert c["invalid_reject"] is True and c["repaired"] is True
    assert c["invalid_cancel_unchanged"] == []
    assert c["accept"] is True and c["stored_cp_mm"] == 4.0
    assert c["accept_undo_steps"] == 1 and c["undo_restores"] is True


def test_dynamics_panel(gui_run):
    c = step_checks(gui_run, "dynamics_panel")
    assert c["opened"] == "DynamicsPanel"
    assert "N\N{MIDDLE DOT}mm" in c["headline"] and "kg\N{MIDDLE DOT}cm" in c["headline"]
    assert "Recommended driving joint" in c["headline"] and "safety factor" in c["headline"]
    assert "no singular configuration" in c["headline"].lower()    # the Bennett: certified
    assert c["peak_torque"] > 0 and c["torque_samples"] == 360
    assert c["axes"] == 3 and c["plotted_points"] == 360         # torque, power, loads
    assert c["csv_first_line"] == "# rational-linkages dynamics study v1"
    assert c["png_bytes"] > 10000
    assert c["second_joint"] == 2 and c["payload_raises_peak"] is True
    assert c["simulation_error_deg"] < 0.1 and c["simulation_progress_calls"] >= 99
    assert "Exudyn" in c["headline_after_simulation"]
    assert c["reject"] is True and c["unchanged"] == [] and c["undo_steps"] == 0


def test_export_command(gui_run):
    """Activated(folder), as macros call it: exports at once (no panel), returns the paths."""
    c = step_checks(gui_run, "export_command")
    assert c["files"] == PRINT_FILES
    assert c["all_exist"] is True and c["reported"] is True
    assert "design.csv" in c["report"] and "plate_1.3mf" in c["report"]
    assert c["document_valid"] is True


def test_commands_act_on_the_selected_mechanism(gui_run):
    """Two mechanisms in one document: nothing selected, a command asks (a message box, no
    export); with a link of the 6R selected it exports the 6R's parts and animates the 6R;
    with the Bennett's sheet selected it saves the Bennett."""
    c = step_checks(gui_run, "two_mechanisms")
    assert c["unselected_export"] is None
    assert [m[0] for m in c["unselected_message"]] == ["error"]
    assert "2 mechanisms" in c["unselected_message"][0][2]
    assert "select one" in c["unselected_message"][0][2]
    assert c["unselected_save_active"] is False
    assert c["selected_stl"] == c["second_parts"] and len(c["second_parts"]) == 18
    assert c["animate_motion"][0] == c["animate_motion"][1]
    assert c["saved_joints"] == 4


def test_unwritable_folder_is_a_message_box(gui_run):
    c = step_checks(gui_run, "two_mechanisms")
    assert c["blocked_export"] is None
    [(kind, _, text)] = c["blocked_message"]
    assert kind == "error" and "a file" in text and "not a folder" in text
    assert "Traceback" not in text and "Error:" not in text


def test_export_panel_settings(gui_run):
    c = step_checks(gui_run, "export_panel")
    assert c["pin_icon"] == ["Pin.svg", True, True]  # the pins' icon in the tree
    assert c["active_with_mechanism"] is True
    assert c["opened"] == "ExportPanel" and c["dialog_open"] is True
    assert all(not c["is_active_while_open"][n] for n in PANEL_COMMANDS)
    assert c["style_items"] == ["pin", "M3", "M4"] and c["style_default"] == "pin"
    assert all(c["style_tooltips"]) and "snap" in c["style_tooltips"][0]
    assert all("screw" in tip and "nut" in tip for tip in c["style_tooltips"][1:])
    assert c["bed_default"] == [220.0, 220.0, 250.0] and c["plates_default"] is True
    assert c["formats"] == ["3MF", "STL"]
    assert c["folder_default"] == c["folder_expected"]
    assert c["browse_button"].startswith("Browse")
    # joint style M3 from the box: the cell, every pin rebuilt (valid), one undo step
    assert c["m3_cell"] == "M3" and c["m3_pin_styles"] == ["M3"] * 4
    assert c["m3_pins_valid"] is True and c["m3_links_valid"] is True
    assert c["m3_pins_rebuilt"] is True and c["m3_invalid_parts"] == []
    # choosing M3 moves none of the panel's fields and buttons (a click meant for a bed
    # field lands on it)
    before, after = c["m3_geometry"]
    assert before == after, (c["m3_geometry"], c["m3_layout"])
    assert "M3" in c["m3_status"]
    assert c["m3_undo_steps"] == 1 and c["m3_undo_names"] == ["Set joint style"]
    assert c["pin_cell"] == "pin" and c["pin_pins_valid"] is True
    assert c["pin_volumes_back"] is True and c["pin_undo_steps"] == 2
    # Enter in a bed box: the value goes into the cell, the panel stays open
    assert c["enter_default_buttons"] >= 1
    assert c["enter_keeps_open"] is True and c["enter_takes_value"] == 230.0
    assert c["enter_cell"].replace(" ", "") == "=230mm"
    assert c["enter_bed_size"] == [230.0, 220.0, 250.0]
    assert c["enter_undo_steps"] == 3 and c["enter_undo_name"] == "Set bed size"
    assert c["bed_back"] == [220.0, 220.0, 250.0] and c["bed_undo_steps"] == 4


def test_export_panel_writes_the_print_files(gui_run):
    c = step_checks(gui_run, "export_panel")
    assert c["result"] == "MechanismExport"
    assert c["paths"] == PRINT_FILES and c["files"] == sorted(PRINT_FILES + ["export.json"])
    assert c["all_nonempty"] is True and c["plate_is_3mf"] is True
    assert c["parts_csv"][0] == ["part", "kind", "count", "plate"]
    printed = [row for row in c["parts_csv"][1:] if row[1] != "hardware"]
    assert [row[0] for row in printed] == BENNETT_PRINTED
    assert all(row[3] == "1" for row in printed)
    lap = [row for row in c["parts_csv"][1:] if row[1] == "hardware"]
    assert sorted(int(row[2]) for row in lap) == [LAP_HARDWARE, LAP_HARDWARE]
    assert all(" M2" in row[0] for row in lap)
    assert c["design_joint_style"] == "pin" and float(c["design_bed_x"]) == 220.0
    # the progress bar went up to 100 %
    assert c["progress_bar"] == [1000, 1000] and c["progress_calls"] > 8
    assert c["progress_values"][-1] == 1000
    assert c["progress_values"] == sorted(c["progress_values"])
    # while the export runs, the bar is in sight and goes up, the step under way beside it
    shown = c["progress_shown"]
    assert len(shown) > 5 and all(in_sight for _, in_sight, _, _ in shown)
    assert [v for v, _, _, _ in shown] == sorted(v for v, _, _, _ in shown)
    assert all(step for _, _, step, _ in shown)
    assert c["step_label"].startswith("Done in")
    # the status: files, plates; the summary: one row per printed part
    assert f"Wrote {len(PRINT_FILES)} files into the folder export_panel:" in c["status"]
    assert f"plate_1.3mf: {len(BENNETT_PRINTED)} part(s)" in c["status"]
    assert "parts.csv" in c["status"] and "design.csv" in c["status"]
    assert c["warnings"] == [] and c["plates"] == 1
    assert c["part_rows"] == c["part_rows_expected"]
    assert [row[0] for row in c["part_rows"]] == BENNETT_PRINTED
    assert all(row[5] == "1" for row in c["part_rows"])
    # only the lap screws and nuts to buy
    assert len(c["hardware_lines"]) == 2 and c["hardware_visible"] is True
    assert all(line.startswith(f"{LAP_HARDWARE} ") and " M2" in line
               for line in c["hardware_lines"])
    # exporting does not change the document; no message boxes, the panel stays open
    assert c["export_undo_steps"] == 0 and c["document_valid"] is True
    assert c["messages"] == [] and c["still_open"] is True


def test_export_panel_errors_and_cancel(gui_run):
    c = step_checks(gui_run, "export_panel")
    # a folder that cannot be made: the message in the status, no traceback, no box
    assert c["error_result"] is None and c["error_still_open"] is True
    assert "cannot create the folder" in c["error_status"]
    assert "Traceback" not in c["error_status"] and c["error_messages"] == []
    # Cancel mid-way: stopped, "cancelled", the panel stays open, nothing else changes
    seen = c["cancel_seen"]
    assert seen["running"] is True and seen["progress_calls"] == 3
    assert 0 < seen["progress"] < 1000
    assert seen["cancel_enabled"] is True and seen["export_enabled"] is False
    assert seen["reject"] is False
    assert c["cancel_result"] is None and c["cancel_progress_calls"] == 3
    assert "cancelled" in c["cancel_status"] and c["cancel_step_label"] == "Cancelled"
    assert c["cancel_still_open"] is True and c["cancel_not_running"] is True
    assert "design.csv" not in c["cancel_files"]
    assert c["cancel_messages"] == [] and c["cancel_undo_steps"] == 0


def test_export_panel_screws_and_a_small_bed(gui_run):
    c = step_checks(gui_run, "export_panel")
    assert c["screws_result"] == "MechanismExport"
    # the hardware of M4 joints: a screw and a nut per joint (and the M2 lap screws and
    # nuts of the link halves), listed in the panel
    hardware = c["screws_hardware"]
    assert sorted(count for _, count in hardware) == [4, 4, LAP_HARDWARE, LAP_HARDWARE]
    assert any("ISO 4762 M4" in text for text, _ in hardware)
    assert any("ISO 4032 M4" in text for text, _ in hardware)
    assert c["screws_hardware_lines"] == [f"{count} \N{MULTIPLICATION SIGN} {text}"
                                          for text, count in hardware]
    assert c["screws_hardware_visible"] is True
    # a bed halfway between the narrowest and the widest part deep: the parts wider than
    # that both ways do not fit, said in the warning colour; the narrower go on a plate
    widths = c["screws_widths"]
    assert widths[-1] - widths[0] > 1.0, widths
    warnings = c["screws_warnings"]
    assert warnings and all("does not fit" in w for w in warnings)
    assert all(w in c["screws_status"] for w in warnings) and c["screws_status_colored"]
    assert c["screws_part_rows"] == c["screws_part_rows_expected"]
    too_large = [row[0] for row in c["screws_part_rows"] if row[5] == "none (too large)"]
    sizes = {row[0]: [float(v) for v in row[1].split(" \N{MULTIPLICATION SIGN} ")]
             for row in c["screws_part_rows"]}
    assert too_large == [label for label, (x, y, _) in sizes.items()
                         if min(x, y) > c["screws_bed_y"]]
    assert 0 < len(too_large) < len(sizes)
    assert len(too_large) == len(warnings)
    assert all(any(w.startswith(label + " ") for w in warnings) for label in too_large)
    assert "plate_1.stl" in c["screws_files"] and "plate_1.3mf" not in c["screws_files"]
    # every change a step of its own; closing and undoing them puts the cells back
    assert c["undo_names"] == ["Set bed size", "Set joint style", "Set bed size",
                               "Set bed size", "Set joint style", "Set joint style"]
    assert c["close"] is True and c["closed"] is True
    assert c["undo_restores_cells"] is True and c["after_undo_valid"] is True
    assert c["after_undo_pin_styles"] == ["pin"] * 4


def test_commands_run_from_the_command_manager(gui_run):
    """Gui.runCommand, as a toolbar button or menu entry does: no arguments."""
    c = step_checks(gui_run, "run_command")
    assert c["animate_opened"] == "AnimatePanel"
    assert c["animate_moved"] is True and c["animate_accept"] is True
    assert c["animate_undo_steps"] == 1 and c["no_active_panel"] is True
    assert c["polynomial_opened"] == "PolynomialPanel"
    assert c["polynomial_accept"] is True and c["polynomial_undo_steps"] == 1
    assert c["RL_CollisionCheck_opened"] == "CollisionPanel"
    assert c["RL_MakeCollisionFree_opened"] == "CollisionFreePanel"
    assert c["RL_EditPhysicalModel_opened"] == "PhysicalModelPanel"
    assert c["RL_NewFromPoses_opened"] == "PosesPanel"
    assert c["RL_Export_opened"] == "ExportPanel"
    assert c["other_undo_steps_after_cancels"] == 1


def test_screenshots_are_not_blank(gui_run):
    shots = gui_run["screenshots"]
    names = sorted(os.path.basename(p) for p in shots)
    assert names == sorted(["mechanism_3d.png", "polynomial_panel.png", "poses_panel.png",
                            "animate_panel.png", "collision_panel.png",
                            "collision_free_panel.png", "clearance_panel.png",
                            "physical_panel.png", "dynamics_panel.png",
                            "export_panel.png", "export_panel_screws.png"])
    for path, stats in shots.items():
        width, height, pixels = read_png(path)
        assert (width, height) == (stats["width"], stats["height"])
        counts = {}
        for p in pixels:
            counts[p] = counts.get(p, 0) + 1
        dark = sum(1 for r, g, b in pixels if r + g + b < 200)
        if stats["kind"] == "view":
            assert (width, height) == (800, 600)
            white = sum(1 for r, g, b in pixels if r + g + b > 720)
            # a white background with the links, axes and tool path drawn on it
            assert dark > 1000, path
            assert white > 0.5 * len(pixels), path
            assert len(pixels) - white > 10000, path
            assert len(counts) > 100, path  # shaded solids, not just lines
        else:
            # the main window: task panel text, toolbars and the 3D view's gradient
            assert width > 1000 and height > 700, path
            assert max(counts.values()) < 0.5 * len(pixels), path  # not one colour
            assert len(counts) > 500 and dark > 5000, path


def test_animation_shows_the_measured_display_rate(gui_run):
    """The status says how many frames were shown in the last second (what the session
    itself counted), not the timer's rate."""
    rate = step_checks(gui_run, "animate_panel")["display_rate"]
    assert rate["kind"] == "ok" and "timer" not in rate["status"]
    assert rate["status"].startswith(f"{rate['panel_rate']:.1f} frames/s shown")
    # the frames the 3D view painted (counted by the session too), one per model update
    assert abs(rate["panel_rate"] - rate["paints_last_second"]) <= 2
    assert abs(rate["paints_last_second"] - rate["moves_last_second"]) <= 3
    assert 0 < rate["panel_rate"] <= rate["timer_rate"] + 2
    print(f"[animation] {rate['panel_rate']:.1f} frames/s shown, the 3D view painted "
          f"{rate['paints_last_second']} times in the last second")


PANEL_HELP = {"RL_NewFromPolynomial": "polynomial", "RL_NewFromPoses": "poses",
              "RL_Animate": "animate", "RL_CollisionCheck": "collision",
              "RL_MakeCollisionFree": "collision-free",
              "RL_EditPhysicalModel": "physical-model", "RL_Export": "export"}


def test_panels_fit_a_small_window(gui_run):
    """At 1366 x 768 with the Report view open, every panel's status and the task dialog's
    OK / Close are in sight, without scrolling the task view."""
    c = step_checks(gui_run, "panels_in_a_small_window")
    assert c["window"] == [1366, 768, True]
    assert sorted(c["panels"]) == sorted(PANEL_COMMANDS)
    for name, row in c["panels"].items():
        assert row["status_in_sight"] is True, (name, row)
        assert row["ok_in_sight"] is True, (name, row)
        assert row["help_in_sight"] is True, (name, row)


def test_enter_never_closes_a_panel(gui_run):
    """Return / Enter in every spin box and line edit of every panel (with OK the default
    button) leaves the panel open; on the task view itself it presses OK (the control)."""
    c = step_checks(gui_run, "panels_in_a_small_window")
    for name, row in c["panels"].items():
        assert row["enter_boxes"] > 0 and row["enter_kept_open"] is True, (name, row)
    assert c["control_enter_on_task_view_closes"] is True


def test_new_panels_open_with_a_hint(gui_run):
    c = step_checks(gui_run, "panels_in_a_small_window")
    assert c["panels"]["RL_NewFromPolynomial"]["status_kind"] == "hint"
    assert c["panels"]["RL_NewFromPoses"]["status_kind"] == "hint"


def test_help_button_of_every_panel(gui_run):
    c = step_checks(gui_run, "panels_in_a_small_window")
    for name, row in c["panels"].items():
        assert row["help_sections"] == [PANEL_HELP[name]], f"{name}: {json.dumps(row)}"

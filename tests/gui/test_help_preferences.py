# SPDX-License-Identifier: GPL-3.0-or-later
"""FreeCAD's real GUI under Xvfb, with a user.cfg of its own (the user's settings stay as
they are): Help -> Rational Linkages help opens the help page; Edit -> Preferences has the
Rational Linkages page, OK stores its fields (in the parameters and in user.cfg on quitting),
Cancel does not; the recompute shortcut the README names; a Design cell edited in the
spreadsheet view rebuilds the links by itself.  The session is help_preferences_session.py."""

import os
import sys
import xml.etree.ElementTree as ET

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from launcher import run_session, save_mechanism_file  # noqa: E402


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("help_prefs")
    user_cfg = out / "user.cfg"
    results = run_session("help_preferences_session.py", out, user_cfg=user_cfg,
                          env={"RL_GUI_MECHANISM": save_mechanism_file(out / "bennett.json")})
    results["user_cfg"] = str(user_cfg)
    return results


def checks(run, step):
    assert step in run["steps"], f"step {step} did not finish: {run['errors']}"
    return run["checks"][step]


def test_no_errors_in_session(run):
    assert run["errors"] == []
    assert run["steps"][-1] == "done"


def test_help_entry_in_help_menu_and_workbench_menu_opens_the_page(run):
    c = checks(run, "help_command")
    assert c["workbench"] == "RationalLinkagesWorkbench"
    assert c["registered"] is True and c["icon"] is True
    assert c["menu_text"] == "Rational Linkages help"
    assert "Rational Linkages help" in c["help_menu"]
    assert c["workbench_menu"][-1] == "Rational Linkages help"
    url = c["expected_url"]
    assert url.startswith("file://") and url.endswith("/docs/help/index.html")
    assert c["menu_opened"] == [url] and c["command_opened"] == [url]
    assert c["section_url"] == url + "#collision-free"


def test_preferences_page_is_registered_and_shows_the_defaults(run):
    c = checks(run, "preferences_page")
    ok = c["ok"]
    assert ok.get("error") is None and not ok.get("left_open")
    assert ok["page_found"] is True
    assert "Rational Linkages" in ok["groups"]
    assert "Cannot find icon" not in ok["report"], ok["report"]   # its icon, not a big X
    assert ok["shown"] == c["defaults_before"]   # a fresh user.cfg: the built-in values
    assert c["defaults_before"]["hub_radius"] == 8.0
    assert c["defaults_before"]["joint_style"] == "pin"


def test_ok_stores_the_fields_and_cancel_does_not(run):
    c = checks(run, "preferences_page")
    after = c["defaults_after_ok"]
    assert (after["hub_radius"], after["bed_x"], after["animation_speed"],
            after["joint_style"]) == (9.5, 300.0, 45.0, "M3")
    assert c["stored"] == [9.5, 300.0, 45.0, 1]
    unchanged = {k: v for k, v in after.items()
                 if k not in ("hub_radius", "bed_x", "animation_speed", "joint_style")}
    assert unchanged == {k: v for k, v in c["defaults_before"].items() if k in unchanged}
    cancel = c["cancel"]
    assert cancel.get("error") is None and not cancel.get("left_open")
    assert cancel["shown"]["hub_radius"] == 9.5 and cancel["shown"]["joint_style"] == "M3"
    assert c["defaults_after_cancel"] == after
    shown = c["reopened"]["shown"]
    assert shown["snap_lip"] == 0.75 and shown["hub_radius"] == 9.5


def test_user_cfg_holds_the_stored_values_after_quitting(run):
    groups = [g for g in ET.parse(run["user_cfg"]).iter("FCParamGroup")
              if g.get("Name") == "RationalLinkages"]
    assert len(groups) == 1
    floats = {e.get("Name"): float(e.get("Value")) for e in groups[0].iter("FCFloat")}
    ints = {e.get("Name"): int(e.get("Value")) for e in groups[0].iter("FCInt")}
    assert floats["hub_radius"] == 9.5 and floats["snap_lip"] == 0.75
    assert ints["joint_style"] == 1


def test_panels_and_new_mechanisms_start_from_the_preferences(run):
    c = checks(run, "panels_start_from_preferences")
    assert c["hub_radius_cell"] == 9.5
    assert c["RL_Animate"] == 45.0
    assert c["RL_CollisionCheck"] == c["RL_MakeCollisionFree"] == 2.5
    assert c["RL_NewFromPolynomial"] == c["RL_NewFromPoses"] == 30.0


def test_recompute_shortcut_is_f5(run):
    """What the README says: Edit -> Refresh (Std_Refresh), F5; Ctrl+R is not it."""
    c = checks(run, "recompute_shortcut")
    assert c["edit_menu_refresh"] == [["&Refresh", "F5"]]
    if c["std_refresh_shortcut"] is not None:
        assert c["std_refresh_shortcut"] == "F5"
    assert "&Refresh" not in c["ctrl_r_actions"]
    print(f"[recompute] Edit menu: {c['edit_menu_refresh']}; Ctrl+R: {c['ctrl_r_actions']}")


def test_design_cell_edited_in_the_spreadsheet_view_rebuilds_the_links(run):
    c = checks(run, "sheet_edit_recomputes")
    assert c["sheet_views"] >= 1
    assert c["cell"].replace(" ", "") == "=9mm"
    assert c["hub_radius"] == [9.0] * 4
    assert c["volume_changed"] is True and c["valid"] is True
    assert c["touched_after_view_edit"] == []
    assert c["touched_after_python_set"] is True     # from Python: recompute yourself
    assert c["hub_radius_after_recompute"] == 8.5


def test_real_opener(run):
    """FreeCAD 0.20 opens the page in its web view (a tab); 1.0 has no Web module and asks
    the system browser (none under Xvfb: no error either)."""
    c = checks(run, "web_view")
    if c["web_module"]:
        assert c["result"] is True and c["new_windows"] == 1
    else:
        assert isinstance(c["result"], bool) and c["new_windows"] == 0

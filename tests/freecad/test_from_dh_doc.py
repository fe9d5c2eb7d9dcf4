# SPDX-License-Identifier: GPL-3.0-or-later
"""Issue 15, item 4, headless: a mechanism document's Design sheet (a_i, alpha_i, d_i in mm
and degrees, at its scale) gives back the same linkage (freecad_rl.mechanism_from_sheet);
a cell edited so that the table no longer moves gives an error naming the condition."""

import numpy as np
import pytest

import freecad_rl
from freecad_rl.workflow import sheet_dh

from paper import BENNETT_DEMO_SCALE, SIX_R_DEMO_SCALE, six_r_mechanism


@pytest.mark.parametrize("name", ["bennett", "six_r"])
def test_design_sheet_round_trips(doc, bennett, name):
    mechanism, scale = ((bennett, BENNETT_DEMO_SCALE) if name == "bennett"
                        else (six_r_mechanism(), SIX_R_DEMO_SCALE))
    freecad_rl.make_mechanism(mechanism, doc, scale=scale)
    rebuilt = freecad_rl.mechanism_from_sheet(doc)
    assert rebuilt.num_joints == mechanism.num_joints
    # the cells hold 9 decimals (mm): the rebuilt table agrees to that, and with the original
    expected = np.array(mechanism.get_design(scale, None).dh, dtype=float)
    got = np.array(rebuilt.get_design(scale, None).dh, dtype=float)
    assert np.allclose(got[:, :2], expected[:, :2], atol=1e-6 * scale)
    assert np.allclose(got[:, 2], expected[:, 2], atol=1e-7)
    assert np.allclose(sheet_dh(doc), expected, atol=1e-6 * scale)


def test_an_edited_sheet_that_no_longer_moves(doc, bennett):
    motion = freecad_rl.make_mechanism(bennett, doc, scale=BENNETT_DEMO_SCALE)
    sheet = motion.Sheet
    a0 = sheet.get("a_0").Value
    sheet.set(sheet.getCellFromAlias("a_0"), f"={a0 * 1.1:.6f} mm")
    doc.recompute()
    with pytest.raises(ValueError, match="a_0"):
        freecad_rl.mechanism_from_sheet(doc)

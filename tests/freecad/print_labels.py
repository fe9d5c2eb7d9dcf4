# SPDX-License-Identifier: GPL-3.0-or-later
"""The labels the print export gives a document's printed parts, worked out from the
layout (not from the export): a link whose layout splits (kinematics.bodies.SplitLayout) is
printed as its halves a and b, every other part under its own label."""

from kinematics.bodies import LinkLayout


def print_labels(objects):
    """Labels of the printed parts of document objects (links and pins), in order."""
    out = []
    for obj in objects:
        link = getattr(getattr(obj, "Proxy", None), "Type", None) == "RationalLinkages::Link"
        split = link and LinkLayout(obj.Proxy.dimensions(obj)).split is not None
        out += [obj.Label + "a", obj.Label + "b"] if split else [obj.Label]
    return out

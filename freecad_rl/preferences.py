# SPDX-License-Identifier: GPL-3.0-or-later
"""The workbench's defaults in FreeCAD's parameter store (Edit -> Preferences -> Rational
Linkages): what new mechanisms, the collision panels and the animation start from.

defaults() and set_default() work headless too.  The page (resources/ui/preferences.ui)
binds its fields to the same entries (prefEntry: the names of defaults(), prefPath:
Mod/RationalLinkages), so FreeCAD loads and saves them itself: numbers as floats,
joint_style as the index of the combo box (an int) in JOINT_STYLES.
"""

import math
import os

import FreeCAD as App

from kinematics.bodies import JOINT_STYLES, MIN_FEATURE, PHYSICAL_DEFAULTS

from . import resources

PARAM_PATH = "User parameter:BaseApp/Preferences/Mod/RationalLinkages"
GROUP = "Rational Linkages"
PAGE_UI = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                       "resources", "ui", "preferences.ui")
#: Fallbacks when nothing is stored: joint length (mm), collision margin (mm), animation
#: speed (degrees per second), the size (mm across) above which hubs, pins and arms grow
#: with the linkage (mechanism_document.SIZE_FOLLOWING_CELLS); the others are
#: PHYSICAL_DEFAULTS and BED_DEFAULTS.
JOINT_LENGTH = 41.0
MARGIN = 1.0
ANIMATION_SPEED = 90.0
SIZE_FOR_RADII = 250.0
_MAX_MM = 1000.0
_BED = (10.0, 10000.0)

__all__ = ["defaults", "cells", "set_default", "reset_default", "limits", "register_page",
           "PARAM_PATH", "GROUP", "PAGE_UI"]


def limits():
    """name -> (fallback, minimum, maximum) of the numeric defaults (mm; the animation
    speed in degrees per second)."""
    from .mechanism_document import BED_DEFAULTS  # lazy: no import cycle
    table = {"joint_length": (JOINT_LENGTH, 1.0, _MAX_MM),
             "size_for_radii": (SIZE_FOR_RADII, 10.0, 10000.0)}
    table.update((name, (value, MIN_FEATURE, _MAX_MM)) for name, value, _ in PHYSICAL_DEFAULTS)
    table.update((name, (value,) + _BED) for name, value, _ in BED_DEFAULTS)
    table["margin"] = (MARGIN, 0.0, 100.0)
    table["animation_speed"] = (ANIMATION_SPEED, 1.0, 1440.0)
    return table


def _group():
    return App.ParamGet(PARAM_PATH)


def _check(name, value, table):
    """The value as stored (float, or joint style text); ValueError if it is not allowed."""
    if name == "joint_style":
        if not isinstance(value, str) or value not in JOINT_STYLES:
            raise ValueError(f"joint_style must be one of {', '.join(JOINT_STYLES)} "
                             f"(got {value!r})")
        return value
    if name not in table:
        raise ValueError(f"unknown default {name!r}; known: joint_style, "
                         f"{', '.join(table)}")
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{name} must be a number (got {type(value).__name__})")
    _, low, high = table[name]
    if not (math.isfinite(value) and low <= value <= high):
        raise ValueError(f"{name} must be from {low:g} to {high:g} (got {value!r})")
    return float(value)


def defaults():
    """Dict of the current defaults: joint_style, joint_length, size_for_radii, the
    physical cells (kinematics.bodies.PHYSICAL_DEFAULTS), bed_x/y/z, margin and
    animation_speed.
    A value that is missing or out of range in the store gives the built-in fallback."""
    group, table = _group(), limits()
    index = group.GetInt("joint_style", 0)
    values = {"joint_style": JOINT_STYLES[index] if 0 <= index < len(JOINT_STYLES)
              else JOINT_STYLES[0]}
    for name, (fallback, _, _) in table.items():
        try:
            values[name] = _check(name, group.GetFloat(name, fallback), table)
        except ValueError:
            values[name] = fallback
    return values


def cells():
    """The Design-sheet part of defaults(): joint_style, the physical cells and bed_x/y/z
    (what make_mechanism's `cells` takes)."""
    from .mechanism_document import BED_DEFAULTS
    names = ["joint_style"] + [name for name, _, _ in PHYSICAL_DEFAULTS + BED_DEFAULTS]
    values = defaults()
    return {name: values[name] for name in names}


def set_default(name, value):
    """Store one default (a name of defaults()); ValueError for an unknown name, a wrong
    type or a value out of range (limits()); nothing is stored then."""
    value = _check(name, value, limits())
    if name == "joint_style":
        _group().SetInt(name, JOINT_STYLES.index(value))
    else:
        _group().SetFloat(name, value)


def reset_default(name=None):
    """Forget the stored value of `name` (None: of every default); ValueError for an
    unknown name."""
    known = ["joint_style", *limits()]
    if name is not None and name not in known:
        raise ValueError(f"unknown default {name!r}; known: {', '.join(known)}")
    group = _group()
    for key in known if name is None else [name]:
        if key == "joint_style":
            group.RemInt(key)
        else:
            group.RemFloat(key)


def register_page():
    """Add the page to Edit -> Preferences (GUI only), with the workbench's icon for its
    group (FreeCAD looks it up as "preferences-" + the group's name in lower case, spaces
    as underscores)."""
    import FreeCADGui as Gui
    Gui.addIcon("preferences-" + GROUP.lower().replace(" ", "_"),
                resources.icon_path("RationalLinkages.svg"))
    Gui.addPreferencePage(PAGE_UI, GROUP)

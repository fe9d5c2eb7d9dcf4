# SPDX-License-Identifier: GPL-3.0-or-later
"""Common ground of the workbench's FeaturePython proxies and view providers.

Feature proxies keep JSON-safe state only (their Type tag and the key of the solid they
built; FreeCAD 0.20 calls __getstate__/__setstate__, 1.x dumps/loads), add their properties
if missing on creation and on restore (migration of older documents), and give objects saved
without the GUI their view provider when the document is opened in the GUI.
"""

import json
import sys

import FreeCAD as App

from kinematics import RationalMechanism

from . import resources

__all__ = ["FeatureProxy", "IconViewProvider", "DesignError", "ensure_view_provider",
           "proxy_type"]

_UNSET = object()


class DesignError(ValueError):
    """What an execute() raises for an error in the design (a bad cell, an impossible
    dimension): FreeCAD marks the object invalid (State 'Invalid', recompute reports it) and
    prints one line, without a traceback.

    FreeCAD prints the traceback of every exception out of a FeaturePython's execute(), with
    the traceback module's limit; so the limit is 0 from this error's creation until FreeCAD
    has formatted it and let go of it (then it is put back as it was)."""

    _saved_limit = _UNSET       # the limit to put back (None: none was set)

    def __init__(self, text):
        super().__init__(text)
        if DesignError._saved_limit is _UNSET:
            DesignError._saved_limit = getattr(sys, "tracebacklimit", None)
        sys.tracebacklimit = 0

    def __del__(self):
        restore_traceback_limit()


def restore_traceback_limit():
    """Put sys.tracebacklimit back as it was before a DesignError (no-op otherwise)."""
    saved, DesignError._saved_limit = DesignError._saved_limit, _UNSET
    if saved is _UNSET:
        return
    if saved is None:
        sys.__dict__.pop("tracebacklimit", None)
    else:
        sys.tracebacklimit = saved


def proxy_type(obj):
    """The Type tag of a workbench object's proxy (None for other objects)."""
    return getattr(getattr(obj, "Proxy", None), "Type", None)


def ensure_view_provider(obj, provider_class):
    """Attach a view provider to an object that has none (one saved headless)."""
    vobj = getattr(obj, "ViewObject", None) if App.GuiUp else None
    if provider_class is not None and vobj is not None and \
            not hasattr(getattr(vobj, "Proxy", None), "getIcon"):
        provider_class(vobj)


class FeatureProxy:
    """Base proxy: subclasses set TYPE, VIEW_PROVIDER and add_properties(obj)."""

    TYPE = None
    VIEW_PROVIDER = None

    def __init__(self, obj):
        self.Type = self.TYPE
        self._reset()
        self.add_properties(obj)
        obj.Proxy = self

    @staticmethod
    def add_properties(obj):
        raise NotImplementedError

    def _reset(self):
        """Forget what is derived from the properties (rebuilt on demand)."""
        self._cache = None
        self._built_key = None

    def onDocumentRestored(self, obj):
        self.add_properties(obj)
        self.Type = self.TYPE
        ensure_view_provider(obj, self.VIEW_PROVIDER)

    def __getstate__(self):
        """The Type tag and, for a solid, the dimensions it was built from (BuiltKey): the
        file holds that solid, so moving a part after the document is opened again does not
        rebuild it (a rebuild of every part would take seconds)."""
        state = {"Type": self.TYPE}
        key = getattr(self, "_built_key", None)
        if isinstance(key, tuple) and all(isinstance(v, (int, float, str)) for v in key):
            state["BuiltKey"] = list(key)
        return state

    def __setstate__(self, state):
        state = state or {}
        self.Type = state.get("Type", self.TYPE)
        self._reset()
        key = state.get("BuiltKey")
        if isinstance(key, list) and all(isinstance(v, (int, float, str)) for v in key):
            self._built_key = tuple(key)

    dumps = __getstate__
    loads = __setstate__

    def mechanism(self, obj):
        """The RationalMechanism of obj.MechanismData (cached on the text); ValueError naming
        the object if the data is missing or bad."""
        data = obj.MechanismData
        cache = getattr(self, "_cache", None)
        if cache is None or cache[0] != data:
            if not data:
                raise ValueError(f"{obj.Label}: no mechanism data")
            try:
                decoded = json.loads(data)
            except json.JSONDecodeError as exc:
                raise ValueError(f"{obj.Label}: mechanism data is not valid JSON: {exc}") \
                    from None
            try:
                cache = (data, RationalMechanism.from_dict(decoded))
            except ValueError as exc:
                raise ValueError(f"{obj.Label}: {exc}") from None
            self._cache = cache
        return cache[1]


class IconViewProvider:
    """Base view provider: an icon (ICON, a file in resources/icons), no state."""

    ICON = None

    def __init__(self, vobj):
        vobj.Proxy = self
        # the tree took the object's icon when it was added, before it had this provider,
        # and asks again only on a change of state (never, for a driver without a shape)
        vobj.signalChangeIcon()

    def attach(self, vobj):
        self.Object = vobj.Object

    def getIcon(self):
        return resources.icon_path(self.ICON)

    def __getstate__(self):
        return None

    def __setstate__(self, state):
        return None

    dumps = __getstate__
    loads = __setstate__

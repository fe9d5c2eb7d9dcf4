# SPDX-License-Identifier: GPL-3.0-or-later
"""One full cycle of a mechanism as an animated GIF (Pillow) or an MP4 video (H.264 through
ffmpeg), rendered offscreen from the document's 3D view.

Frame k shows the driving joint 0 at 360 k / frames degrees (k = 0 .. frames-1: the next
frame would be frame 0 again, so the animation loops without a stutter).  The camera is the
3D view's (direction and zoom as the user left them), or with `view` a standard view fitted
to everything the scene shows over the whole cycle; the 3D view, the mechanism's angle and
the undo history are as they were afterwards.  Needs FreeCAD's GUI (under Xvfb too).
"""

import errno
import importlib
import math
import numbers
import os
import shutil
import subprocess
import tempfile

import FreeCAD as App

from kinematics.limits import real_number

from . import workflow
from .mechanism_document import current_mechanism, joint_pins
from .writing import check_writable, write_file

__all__ = ["export_animation", "check_animation_arguments", "frame_angles", "gif_durations",
           "FORMATS", "STANDARD_VIEWS", "MIN_FRAMES", "MAX_FRAMES", "MIN_SIDE", "MAX_SIDE",
           "MIN_FPS", "MAX_FPS", "MAX_GIF_FPS", "MAX_GIF_PIXELS", "FFMPEG_PACKAGE",
           "FITTED_VIEW", "CANCELLED"]

#: File extension -> what is written.
FORMATS = {".gif": "animated GIF", ".mp4": "MP4 video (H.264, yuv420p)"}
MIN_FRAMES = 2
MAX_FRAMES = 3600
#: Width and height of a frame (pixels).
MIN_SIDE = 16
MAX_SIDE = 4096
#: Frames per second.  GIF delays are whole hundredths of a second and players slow down
#: delays under 20 ms, hence at most 50 for a GIF.
MIN_FPS = 1.0
MAX_FPS = 120.0
MAX_GIF_FPS = 50.0
#: A GIF's frames are held in memory (one byte per pixel) until the file is written.
MAX_GIF_PIXELS = 300_000_000
#: The Debian package that provides ffmpeg.
FFMPEG_PACKAGE = "ffmpeg"
#: `view` names -> the camera's orientation (quaternion x, y, z, w) of FreeCAD's standard view
#: of that name (set on the camera directly: no camera animation).
_HALF = math.sqrt(0.5)
STANDARD_VIEWS = {"Isometric": (0.424708, 0.17592, 0.339851, 0.820473),
                  "Dimetric": (0.567952, 0.103751, 0.146726, 0.803205),
                  "Trimetric": (0.446015, 0.119509, 0.229575, 0.856787),
                  "Front": (_HALF, 0.0, 0.0, _HALF), "Rear": (0.0, _HALF, _HALF, 0.0),
                  "Top": (0.0, 0.0, 0.0, 1.0), "Bottom": (1.0, 0.0, 0.0, 0.0),
                  "Left": (-0.5, 0.5, 0.5, -0.5), "Right": (0.5, 0.5, 0.5, 0.5)}
#: The `view` name of the 3D view's own direction, fitted to the cycle like a standard view.
FITTED_VIEW = "Fitted"
#: Driving angles sampled to fit a standard view to the cycle, and to choose a GIF's colours.
FIT_SAMPLES = 24
PALETTE_SAMPLES = 4
#: Room around the cycle's bounding box when a standard view is fitted (1 = tight).
FIT_SLACK = 1.05

#: The message of the RuntimeError of a cancelled export (as printing's and export's).
CANCELLED = "cancelled"


def _whole_number(x, what, low, high):
    if not isinstance(x, numbers.Integral) or isinstance(x, bool):
        raise ValueError(f"{what} must be a whole number from {low} to {high}, got {x!r:.40}")
    if not low <= int(x) <= high:
        raise ValueError(f"{what} must be from {low} to {high}, got {int(x)}")
    return int(x)


def check_animation_arguments(path, frames=120, fps=30, size=(800, 600), view=None):
    """(path, extension, frames, fps, (width, height), view) checked: the extension one of
    FORMATS, frames a whole number MIN_FRAMES..MAX_FRAMES, fps MIN_FPS..MAX_FPS (a GIF at
    most MAX_GIF_FPS), width and height whole numbers MIN_SIDE..MAX_SIDE (even for MP4),
    a GIF at most MAX_GIF_PIXELS pixels in all, `view` None, FITTED_VIEW or a name of
    STANDARD_VIEWS (any case); the folder of `path` writable.  ValueError (OSError for the folder) naming
    what is wrong."""
    if not isinstance(path, (str, os.PathLike)) or not os.fspath(path):
        raise ValueError(f"the animation's path must be a file name, got {path!r:.60}")
    path = os.path.abspath(os.path.expanduser(os.fspath(path)))
    extension = os.path.splitext(path)[1].lower()
    if extension not in FORMATS:
        raise ValueError(f"cannot export an animation as {os.path.basename(path)!r}: the "
                         "file name must end in "
                         + " or ".join(f"{ext} ({text})" for ext, text in FORMATS.items()))
    frames = _whole_number(frames, "the number of frames", MIN_FRAMES, MAX_FRAMES)
    top = MAX_GIF_FPS if extension == ".gif" else MAX_FPS
    fps = real_number(fps, "the frames per second", MIN_FPS, top)
    if not isinstance(size, (tuple, list)) or len(size) != 2:
        raise ValueError(f"the size must be (width, height) in pixels, got {size!r:.60}")
    width, height = (_whole_number(s, f"the {name} (pixels)", MIN_SIDE, MAX_SIDE)
                     for s, name in zip(size, ("width", "height")))
    if extension == ".mp4" and (width % 2 or height % 2):
        raise ValueError(f"an MP4 video (H.264, yuv420p) needs an even width and height, got "
                         f"{width} x {height}")
    if extension == ".gif" and frames * width * height > MAX_GIF_PIXELS:
        raise ValueError(f"a GIF of {frames} frames of {width} x {height} holds "
                         f"{frames * width * height / 1e6:.0f} million pixels, more than "
                         f"the {MAX_GIF_PIXELS / 1e6:.0f} million it may hold in memory: "
                         "fewer frames, a smaller size, or an MP4 video")
    if view is not None:
        names = {name.lower(): name for name in (FITTED_VIEW, *STANDARD_VIEWS)}
        if not isinstance(view, str) or view.strip().lower() not in names:
            raise ValueError(f"unknown view {view!r:.40}: use None (the 3D view's camera), "
                             f"{FITTED_VIEW!r} (its direction, fitted to the cycle) or one of "
                             f"{', '.join(STANDARD_VIEWS)}")
        view = names[view.strip().lower()]
    check_writable(path)
    return path, extension, frames, fps, (width, height), view


def frame_angles(frames):
    """Driving angles (degrees) of the frames: 360 k / frames, k = 0 .. frames-1."""
    return [360.0 * k / frames for k in range(frames)]


def gif_durations(frames, fps):
    """Delay (ms, whole hundredths of a second as GIF stores them) of each frame: frame k
    ends at round(100 (k+1) / fps) hundredths, so the cycle lasts frames / fps seconds."""
    ends = [round(100.0 * k / fps) for k in range(frames + 1)]
    return [10 * (b - a) for a, b in zip(ends, ends[1:])]


def _ffmpeg():
    program = shutil.which("ffmpeg")
    if program is None:
        raise OSError(errno.ENOENT, "cannot write an MP4 video: the program ffmpeg is not "
                                    "installed (on Debian or Ubuntu: sudo apt-get install "
                                    f"{FFMPEG_PACKAGE}); a .gif needs no ffmpeg")
    return program


def _pillow():
    try:
        from PIL import Image
    except ImportError:
        raise OSError(errno.ENOENT, "the Python package Pillow is not installed (on Debian "
                                    "or Ubuntu: sudo apt-get install python3-pil)") from None
    return Image


def _open_document(doc):
    """`doc` if it is a document that is open; else ValueError (a closed one included)."""
    try:
        open_documents = App.listDocuments()
        is_open = isinstance(doc, App.Document) and open_documents.get(doc.Name) is doc
    except (AttributeError, ReferenceError, RuntimeError):   # a closed document
        is_open = False
    if not is_open:
        raise ValueError("export_animation needs an open FreeCAD document, got "
                         + ("a closed one" if isinstance(doc, App.Document) else
                            type(doc).__name__))
    return doc


def _view_3d(doc):
    """The document's active 3D view (or its first 3D view when another view is active)."""
    import FreeCADGui as Gui
    gui_doc = Gui.getDocument(doc.Name)
    views = [gui_doc.ActiveView] + list(gui_doc.mdiViewsOfType("Gui::View3DInventor"))
    for view in views:
        if hasattr(view, "saveImage") and hasattr(view, "getCameraNode"):
            return view
    raise ValueError(f"document {doc.Label!r} has no 3D view open: open one "
                     "(View -> Create new view, or double-click the document) and try again")


#: FreeCAD's parameter of how the 3D view saves pictures; "FramebufferObject" renders in the
#: view's own OpenGL context, the same pixels as the default method at a third of its time.
PICTURE_PARAMETERS = "User parameter:BaseApp/Preferences/View"
PICTURE_METHOD = ("SavePicture", "FramebufferObject")
_UNSET = "<unset: FreeCAD's default>"


class _KeptAsItWas:
    """Context manager: while it is open, pictures are saved by PICTURE_METHOD, nothing is
    selected (a selected link would be drawn in the highlight colour) and the mechanism
    may move; afterwards the mechanism's angle, the 3D view's camera, the selection, the
    undo history and the picture method are as they were.  Angle changes join a
    transaction of the caller (a task panel's), else one that is aborted at the end."""

    def __init__(self, doc, motion, view):
        self.doc, self.motion, self.view = doc, motion, view

    def __enter__(self):
        self.angle = float(self.motion.Angle)
        importlib.import_module("pivy.coin")  # FreeCAD 1.0 wraps camera nodes only after this
        # FreeCAD 1.0 turns the camera to a standard view (viewFront() and the like) in an
        # animation that goes on in Qt's event loop after the call has returned: the events
        # of the export's recomputes would go on turning the camera, and at its end the
        # animation sets its target orientation, over a fitted standard view (the mechanism
        # then drawn from the wrong side, a fraction of the frame).  Stopped where it is, the
        # camera stays as it is now, for every frame and when restored.  (0.20: stops a spin.)
        self.view.stopAnimating()
        self.camera = self.view.getCameraNode()
        self.saved_camera = self.camera.copy()   # every field, exactly
        self.saved_camera.ref()
        self.own = bool(self.doc.UndoMode) and App.getActiveTransaction() is None
        if self.own:
            self.doc.openTransaction("Export animation")
        self.parameters = App.ParamGet(PICTURE_PARAMETERS)
        name, method = PICTURE_METHOD
        self.method = self.parameters.GetString(name, _UNSET)
        self.parameters.SetString(name, method)
        import FreeCADGui as Gui
        self.selection = [(item.Object, list(item.SubElementNames))
                          for item in Gui.Selection.getSelectionEx(self.doc.Name)]
        Gui.Selection.clearSelection()
        return self

    def __exit__(self, *exc):
        try:
            if float(self.motion.Angle) != self.angle:
                workflow.set_angle(self.doc, self.angle, self.motion)
        finally:
            if self.own:
                self.doc.abortTransaction()
                self.doc.recompute()
            self.camera.copyFieldValues(self.saved_camera)
            self.saved_camera.unref()
            name = PICTURE_METHOD[0]
            if self.method == _UNSET:
                self.parameters.RemString(name)
            else:
                self.parameters.SetString(name, self.method)
            self._reselect()
        return False

    def _reselect(self):
        import FreeCADGui as Gui
        for obj, subs in self.selection:
            try:
                if subs:
                    for sub in subs:
                        Gui.Selection.addSelection(obj, sub)
                else:
                    Gui.Selection.addSelection(obj)
            except (RuntimeError, ReferenceError):   # deleted meanwhile
                pass


class _Renderer:
    """Renders the frames: moves the mechanism, saves the 3D view offscreen into a
    temporary folder, reads the picture back as a Pillow RGB image; counts the steps for
    `progress` (cancel: RuntimeError "cancelled")."""

    def __init__(self, doc, motion, view, size, folder, progress, total):
        self.doc, self.motion, self.view, self.size = doc, motion, view, size
        self.folder, self.progress, self.total = folder, progress, total
        self.done = 0
        self.Image = _pillow()

    def step(self):
        """One step more done; RuntimeError "cancelled" when progress says stop."""
        self.done += 1
        self.ask()

    def ask(self):
        if self.progress is not None and self.progress(self.done, self.total) is False:
            raise RuntimeError(CANCELLED)

    def move(self, angle):
        workflow.set_angle(self.doc, angle, self.motion)

    def render(self, angle):
        """The frame at `angle` (degrees of joint 0) as an RGB image of exactly `size`."""
        self.move(angle)
        name = os.path.join(self.folder, f"frame_{self.done:05d}.bmp")
        width, height = self.size
        self.view.saveImage(name, width, height, "Current")
        if not os.path.exists(name):
            raise OSError(errno.EIO, f"FreeCAD's 3D view saved no picture ({name})")
        with self.Image.open(name) as picture:
            rgb = picture.convert("RGB")
        os.remove(name)
        if rgb.size != self.size:
            raise OSError(errno.EIO, f"FreeCAD's 3D view rendered {rgb.size[0]} x "
                                     f"{rgb.size[1]} pixels instead of {width} x {height}")
        return rgb

    def fit(self, view_name, angles, parts):
        """Turn the camera to the standard view `view_name` (FITTED_VIEW: keep its direction)
        and fit it to `parts` (document objects with a Shape) over `angles`: their bounding
        boxes, placed at each angle and taken in the camera's axes (x right, y up, z back),
        fill the frame (FIT_SLACK).  From the shapes, not the scene graph: what else the
        view shows does not count."""
        from pivy import coin
        camera = self.view.getCameraNode()
        if view_name == FITTED_VIEW:
            x, y, z, w = camera.orientation.getValue().getValue()
        else:
            x, y, z, w = STANDARD_VIEWS[view_name]
        norm = math.sqrt(x * x + y * y + z * z + w * w)
        turn = App.Rotation(x / norm, y / norm, z / norm, w / norm)
        to_camera = turn.inverted()
        camera.orientation.setValue(coin.SbRotation(*turn.Q))
        corners = {}
        for obj in parts:
            local = obj.Shape.copy()
            local.Placement = App.Placement()
            box = local.BoundBox
            corners[obj.Name] = [App.Vector(box.XMin if i & 1 else box.XMax,
                                            box.YMin if i & 2 else box.YMax,
                                            box.ZMin if i & 4 else box.ZMax)
                                 for i in range(8)]
        seen = []
        for angle in angles:
            self.move(angle)
            for obj in parts:
                placement = obj.getGlobalPlacement()
                seen.extend(to_camera.multVec(placement.multVec(c))
                            for c in corners[obj.Name])
            self.step()
        if not seen:
            return
        low = [min(p[k] for p in seen) for k in range(3)]
        high = [max(p[k] for p in seen) for k in range(3)]
        center = App.Vector(*((a + b) / 2 for a, b in zip(low, high)))
        across, up, depth = (b - a for a, b in zip(low, high))
        width, height = self.size
        aspect = width / height
        # the camera's height is the frame's height (its width when the frame is portrait)
        size = FIT_SLACK * (max(up, across / aspect) if aspect >= 1 else
                            max(across, up * aspect))
        size = max(size, 1e-6)
        if camera.isOfType(coin.SoPerspectiveCamera.getClassTypeId()):
            distance = size / 2 / math.tan(camera.heightAngle.getValue() / 2) + depth / 2
        else:
            camera.height.setValue(size)
            distance = depth + 1.0
        position = turn.multVec(center + App.Vector(0, 0, distance))
        camera.position.setValue(position.x, position.y, position.z)
        camera.focalDistance.setValue(distance)
        camera.nearDistance.setValue(max(distance - depth, 1e-3 * distance))
        camera.farDistance.setValue(distance + depth)

    def frames(self, angles, convert=None):
        """The frames at `angles`, each after convert(rgb) if given (a generator)."""
        for angle in angles:
            rgb = self.render(angle)
            yield rgb if convert is None else convert(rgb)
            self.step()


def _gif_palette(renderer, angles):
    """A 256-colour palette image for every frame: median cut of frames at a few angles."""
    Image = renderer.Image
    samples = []
    for angle in angles:
        rgb = renderer.render(angle)
        rgb.thumbnail((max(rgb.width // 2, 1), max(rgb.height // 2, 1)))
        samples.append(rgb)
        renderer.step()
    sheet = Image.new("RGB", (samples[0].width, sum(s.height for s in samples)))
    top = 0
    for sample in samples:
        sheet.paste(sample, (0, top))
        top += sample.height
    median_cut = getattr(getattr(Image, "Quantize", Image), "MEDIANCUT")
    return sheet.quantize(256, method=median_cut)


def _write_gif(tmp, renderer, angles, fps):
    Image = renderer.Image
    palette = _gif_palette(renderer, [angles[k * len(angles) // PALETTE_SAMPLES]
                                      for k in range(PALETTE_SAMPLES)])
    no_dither = getattr(getattr(Image, "Dither", Image), "NONE")
    frames = renderer.frames(angles, lambda rgb: rgb.quantize(palette=palette,
                                                              dither=no_dither))
    first = next(frames)
    # frames are rendered while Pillow collects them; it writes once it has all
    first.save(tmp, format="GIF", save_all=True, append_images=frames, loop=0,
               duration=gif_durations(len(angles), fps), optimize=False)


def _write_mp4(tmp, renderer, angles, fps):
    width, height = renderer.size
    command = [_ffmpeg(), "-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo",
               "-pix_fmt", "rgb24", "-s", f"{width}x{height}", "-framerate", repr(float(fps)),
               "-i", "-", "-an", "-c:v", "libx264", "-pix_fmt", "yuv420p",
               "-movflags", "+faststart", "-f", "mp4", tmp]
    log_path = os.path.join(renderer.folder, "ffmpeg.log")
    with open(log_path, "wb") as log:
        process = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                                   stderr=log)
        try:
            for rgb in renderer.frames(angles):
                process.stdin.write(rgb.tobytes())
            process.stdin.close()
            status = process.wait()
        except BrokenPipeError:
            status = process.wait()
        except BaseException:
            process.kill()
            process.wait()
            raise
    if status != 0:
        with open(log_path, encoding="utf-8", errors="replace") as fh:
            said = " ".join(fh.read().split())[-400:]
        raise OSError(errno.EIO, f"ffmpeg failed (exit status {status}): "
                                 f"{said or 'it said nothing'}")


def export_animation(doc, path, frames=120, fps=30, size=(800, 600), view=None, motion=None,
                     progress=None):
    """Write one full cycle of the mechanism of `motion` (default: the document's only or
    selected one) to `path`: .gif an animated GIF that loops forever (Pillow; one palette
    for all frames; delays in hundredths of a second averaging 1000 / fps ms), .mp4 an
    H.264 video (yuv420p) through ffmpeg.  `frames` frames at driving angles 360 k / frames
    degrees, each `size` = (width, height) pixels, rendered offscreen from the document's
    3D view: its camera, or with `view` (a name of STANDARD_VIEWS) that direction fitted to
    the whole cycle (FITTED_VIEW: the camera's own direction, fitted).  progress(done, total) is called before the first step and after each
    (fitting and colour samples, then the frames); returning False cancels (RuntimeError
    "cancelled").  The file is written atomically: cancelled or failed, nothing is left and
    an old file is intact.  The mechanism's angle, the 3D view's camera and the undo
    history are restored.  Returns the path written.

    ValueError for bad arguments (check_animation_arguments), an incomplete or out-of-date
    mechanism, a document without a 3D view; OSError for an unwritable path, a missing
    ffmpeg (for .mp4) or Pillow; RuntimeError without FreeCAD's GUI (headless)."""
    path, extension, frames, fps, size, view = check_animation_arguments(
        path, frames, fps, size, view)
    if progress is not None and not callable(progress):
        raise ValueError(f"progress must be a function (done, total) or None, got "
                         f"{progress!r:.40}")
    if not App.GuiUp:
        raise RuntimeError("export_animation needs FreeCAD's GUI to render the 3D view; "
                           "freecadcmd has none.  Without a display, run the macro in the "
                           "GUI on a virtual one: xvfb-run freecad your_macro.py")
    if extension == ".mp4":
        _ffmpeg()
    _pillow()
    doc = _open_document(doc)
    if motion is not None and getattr(getattr(motion, "Document", None), "Name", None) \
            != doc.Name:
        raise ValueError(f"{getattr(motion, 'Label', motion)!r:.60} is not in document "
                         f"{doc.Label!r}")
    motion, links, _ = current_mechanism(doc, motion)
    view_3d = _view_3d(doc)
    angles = frame_angles(frames)
    total = (FIT_SAMPLES if view else 0) + (PALETTE_SAMPLES if extension == ".gif" else 0) \
        + frames
    write = _write_gif if extension == ".gif" else _write_mp4
    with tempfile.TemporaryDirectory(prefix="rl_animation_") as folder, \
            _KeptAsItWas(doc, motion, view_3d):
        renderer = _Renderer(doc, motion, view_3d, size, folder, progress, total)
        renderer.ask()
        if view:
            renderer.fit(view, frame_angles(FIT_SAMPLES), links + joint_pins(doc, motion))
        return write_file(path, lambda tmp: write(tmp, renderer, angles, fps))


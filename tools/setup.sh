#!/usr/bin/env bash
# Idempotent set-up on Debian 12 (and 13): FreeCAD, Xvfb, the Python dependencies for FreeCAD's
# own interpreter, and the workbench registered in FreeCAD's user Mod folder.
# Prints the dependency folder on its last line.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
sudo_cmd=""
[ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"

need_apt=()
command -v freecadcmd >/dev/null 2>&1 || need_apt+=(freecad)
command -v xvfb-run >/dev/null 2>&1 || need_apt+=(xvfb xauth)
/usr/bin/python3 -m pip --version >/dev/null 2>&1 || need_apt+=(python3-pip)
# scipy (the collision-free search): Debian's, built against the release's own numpy
/usr/bin/python3 -c 'import scipy.optimize' >/dev/null 2>&1 || need_apt+=(python3-scipy)
# ffmpeg: MP4 animation export (GIF needs only Pillow, which FreeCAD pulls in)
command -v ffmpeg >/dev/null 2>&1 || need_apt+=(ffmpeg)
# prusa-slicer: slices printed parts to measure filament, support and print time (kinematics.slicer)
command -v prusa-slicer >/dev/null 2>&1 || need_apt+=(prusa-slicer)
# QtTest for the PySide that FreeCAD uses (the GUI tests send real key and mouse events);
# only where the release packages it
for pyside in PySide2 PySide6; do
    if /usr/bin/python3 -c "import $pyside" >/dev/null 2>&1 \
            && ! /usr/bin/python3 -c "import $pyside.QtTest" >/dev/null 2>&1; then
        package="python3-${pyside,,}.qttest"
        apt-cache show "$package" >/dev/null 2>&1 && need_apt+=("$package")
    fi
done
if [ ${#need_apt[@]} -gt 0 ]; then
    echo "setup: installing Debian packages: ${need_apt[*]}" >&2
    $sudo_cmd apt-get update -qq >&2
    DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends \
        "${need_apt[@]}" >&2
fi

user_dir="$(freecadcmd -c 'import FreeCAD; print("USERDIR=" + FreeCAD.getUserAppDataDir())' 2>/dev/null \
            | sed -n 's/^USERDIR=//p' | tail -n 1)"
[ -n "$user_dir" ] || { echo "setup: could not ask FreeCAD for its user data folder" >&2; exit 1; }
pyver="$(/usr/bin/python3 -c 'import sys; print("py%d%d" % sys.version_info[:2])')"
site="${user_dir%/}/AdditionalPythonPackages/rational_linkages/$pyver"
stamp="$site/.requirements"
if ! cmp -s "$here/tools/requirements.txt" "$stamp"; then
    echo "setup: installing Python packages into $site" >&2
    rm -rf "$site"
    mkdir -p "$site"
    /usr/bin/python3 -m pip install --quiet --disable-pip-version-check --no-warn-conflicts \
        --root-user-action=ignore --target "$site" -r "$here/tools/requirements.txt" >&2
    cp "$here/tools/requirements.txt" "$stamp"
fi

mod="${user_dir%/}/Mod"
mkdir -p "$mod"
link="$mod/RationalLinkages"
if [ "$(readlink -f "$link" 2>/dev/null)" != "$here" ]; then
    if [ -L "$link" ] || [ ! -e "$link" ]; then
        ln -sfn "$here" "$link"
        echo "setup: registered the workbench: $link -> $here" >&2
    else
        echo "setup: $link exists and is not our link; leaving it alone" >&2
    fi
fi
echo "$site"

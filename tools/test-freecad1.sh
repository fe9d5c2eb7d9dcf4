#!/usr/bin/env bash
# `make test-freecad1`: the headless FreeCAD tests (tests/freecad) and the GUI tests (tests/gui)
# under FreeCAD 1.0, in a Debian 13 ("trixie") root made with debootstrap.
#
# The root lives outside the checkout, in $RL_FREECAD1_ROOT (default
# /var/cache/rational-linkages/trixie-root), and is built once: a stamp file in it records
# what was installed, so later runs reuse it.  The mirror is the one in this machine's apt
# sources ($RL_DEBIAN_MIRROR overrides it).  Each run bind-mounts the checkout at
# /work/checkout inside the root and runs tools/run.sh + pytest there, exactly as `make test`
# does on the host: tools/setup.sh installs the Python dependencies into FreeCAD 1.0's user
# data folder (HOME=/root inside the root).  All mounts are made in a private mount and PID
# namespace (unshare) and are unmounted on exit, failure included; pytest gets its own network
# namespace, so its Xvfb cannot clash with X displays on the host.  Arguments go to pytest in
# place of the default test folders (tests/freecad tests/gui).  Needs root (or sudo).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export PATH="$PATH:/usr/local/sbin:/usr/sbin:/sbin"

if [ "$(id -u)" -ne 0 ]; then
    exec sudo --preserve-env=RL_FREECAD1_ROOT,RL_DEBIAN_MIRROR "$here/tools/test-freecad1.sh" "$@"
fi

suite=trixie
root="$(realpath -m "${RL_FREECAD1_ROOT:-/var/cache/rational-linkages/trixie-root}")"
checkout_in_root=/work/checkout
apt_packages=(freecad xvfb xauth python3-pip python3-scipy ffmpeg prusa-slicer ca-certificates)
# What the root was built from; a change here (or a missing stamp) re-provisions it.
recipe="rational-linkages FreeCAD 1.0 root v4: suite=$suite packages=${apt_packages[*]}"
stamp="$root/.rational-linkages-root"

log() { echo "test-freecad1: $*" >&2; }

# the root is deleted and rebuilt when its stamp is stale: never let that be a folder of ours
case "$root/" in
    "$here"/*) log "the root ($root) must lie outside the checkout"; exit 2 ;;
esac
case "$here/" in
    "$root"/*) log "the root ($root) must not contain the checkout"; exit 2 ;;
esac
case "$root" in
    /*/*) ;;
    *) log "refusing to use $root as the root (give a folder at least two levels deep)"; exit 2 ;;
esac
case "$root" in
    /usr/*|/etc/*|/boot/*|/dev/*|/proc/*|/sys/*|/run/*|/bin/*|/sbin/*|/lib/*|/lib64/*)
        log "refusing to use $root as the root"; exit 2 ;;
esac
owned="$root/.made-by-rational-linkages"  # a non-empty folder without it is never deleted

# --- the inner part: runs in a private mount and PID namespace (see the end of the file) ---
if [ "${1:-}" = "--in-namespace" ]; then
    shift
    mounted=()
    cleanup() {
        local rc=$? i
        for ((i = ${#mounted[@]} - 1; i >= 0; i--)); do
            umount -R "${mounted[i]}" 2>/dev/null || umount -R -l "${mounted[i]}" \
                || log "could not unmount ${mounted[i]}"
        done
        exit "$rc"
    }
    trap cleanup EXIT
    trap 'exit 130' INT
    trap 'exit 143' TERM
    mount --make-rprivate /
    mount_in_root() {  # mount_in_root TARGET MOUNT-ARGS...
        local target="$root$1"
        shift
        mkdir -p "$target"
        mount "$@" "$target"
        mounted+=("$target")
    }
    mount_in_root /proc -t proc proc
    mount_in_root /sys -t sysfs sysfs
    mount_in_root /dev --rbind /dev
    mount_in_root /tmp -t tmpfs -o mode=1777 tmpfs
    if [ "$1" = "--with-checkout" ]; then
        shift
        mount_in_root "$checkout_in_root" --bind "$here"
    fi
    # what apt and pip need to reach the package registries as the host does
    cp -L /etc/resolv.conf "$root/etc/resolv.conf"
    [ -f /etc/pip.conf ] && cp /etc/pip.conf "$root/etc/pip.conf"
    if [ -d /usr/local/share/ca-certificates ] && [ -x "$root/usr/sbin/update-ca-certificates" ] \
        && ! diff -rq /usr/local/share/ca-certificates "$root/usr/local/share/ca-certificates" \
            >/dev/null 2>&1; then
        mkdir -p "$root/usr/local/share/ca-certificates"
        cp -a /usr/local/share/ca-certificates/. "$root/usr/local/share/ca-certificates/"
        chroot "$root" /usr/sbin/update-ca-certificates >/dev/null 2>&1 \
            || log "update-ca-certificates failed in the root"
    fi
    env_vars=(HOME=/root LANG=C.UTF-8 LC_ALL=C.UTF-8 "TERM=${TERM:-dumb}"
              PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
              DEBIAN_FRONTEND=noninteractive)
    while IFS= read -r var; do
        case "${!var}" in  # a host path that the root does not have would only warn
            /*) [ -e "$root${!var}" ] || continue ;;
        esac
        env_vars+=("$var=${!var}")
    done < <(compgen -e | grep -E '^(PIP_[A-Z_]+|https?_proxy|HTTPS?_PROXY|no_proxy|NO_PROXY|CI)$' \
             || true)
    # the child gets its own exit status through; cleanup() unmounts
    chroot "$root" /usr/bin/env -i "${env_vars[@]}" "$@"
    exit $?
fi

in_root() {  # in_root [--with-checkout] COMMAND...: run COMMAND inside the root
    unshare --mount --pid --fork --propagation private "$here/tools/test-freecad1.sh" --in-namespace "$@"
}

debian_mirror() {
    if [ -n "${RL_DEBIAN_MIRROR:-}" ]; then
        echo "$RL_DEBIAN_MIRROR"
        return
    fi
    local uri=""
    if [ -r /etc/apt/sources.list.d/debian.sources ]; then
        # deb822 stanzas: the URIs of the first stanza that is not a security suite
        uri="$(awk 'BEGIN { RS = ""; FS = "\n" }
            { uris = ""; suites = ""
              for (i = 1; i <= NF; i++) {
                  if ($i ~ /^[Uu][Rr][Ii][Ss]:/) { uris = $i; sub(/^[^:]*:[ \t]*/, "", uris) }
                  if ($i ~ /^[Ss]uites:/) { suites = $i }
              }
              if (uris != "" && suites !~ /-security/) { split(uris, u, /[ \t]+/); print u[1]; exit }
            }' /etc/apt/sources.list.d/debian.sources)"
    fi
    if [ -z "$uri" ] && [ -r /etc/apt/sources.list ]; then
        uri="$(awk '$1 == "deb" { for (i = 2; i <= NF; i++) if ($i ~ /^[a-z+]+:\/\//) {
                       if ($(i + 1) !~ /-security/) { print $i; exit } ; break } }' \
               /etc/apt/sources.list)"
    fi
    [ -n "$uri" ] || { log "no Debian mirror in this machine's apt sources; set RL_DEBIAN_MIRROR"; return 1; }
    echo "${uri%/}"
}

build_root() {
    local t0=$SECONDS
    if [ ! -e "$root/.debootstrap-complete" ]; then
        if findmnt -rn -o TARGET | grep -q -F "$root/"; then
            log "something is mounted below $root; unmount it first"; exit 1
        fi
        if ! command -v debootstrap >/dev/null 2>&1; then
            log "installing debootstrap"
            apt-get update -qq
            DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
                debootstrap >/dev/null
        fi
        local mirror
        mirror="$(debian_mirror)"
        log "building a Debian 13 root in $root from $mirror (a few minutes, about 2.5 GB)"
        if [ -e "$root" ] && [ ! -e "$owned" ] && [ -n "$(ls -A "$root" 2>/dev/null)" ]; then
            log "$root exists, is not empty and was not made by this script; leaving it alone"
            exit 1
        fi
        rm -rf --one-file-system "$root"
        mkdir -p "$root"
        touch "$owned"
        # in its own mount namespace, so nothing debootstrap mounts can outlive it
        unshare --mount --propagation private \
            debootstrap --variant=minbase "$suite" "$root" "$mirror" >"$root.debootstrap.log" 2>&1 \
            || { log "debootstrap failed; see $root.debootstrap.log"; tail -n 20 "$root.debootstrap.log" >&2; exit 1; }
        touch "$root/.debootstrap-complete"
    fi
    log "installing ${apt_packages[*]} in the root (FreeCAD 1.0 from Debian 13)"
    printf 'APT::Install-Recommends "false";\nAPT::Install-Suggests "false";\n' \
        >"$root/etc/apt/apt.conf.d/90rational-linkages"
    in_root /bin/sh -c "apt-get update -qq && apt-get install -y -qq --no-install-recommends \
        ${apt_packages[*]} >/dev/null && apt-get clean"
    echo "$recipe" >"$stamp"
    log "root ready in $((SECONDS - t0)) s ($(du -sh --one-file-system "$root" | cut -f1))"
}

# one build at a time; tests of two checkouts may share the root one after the other
mkdir -p "$(dirname "$root")"
exec 9>"$root.lock"
flock -x 9  # building: alone
if [ "$(cat "$stamp" 2>/dev/null)" != "$recipe" ]; then
    build_root
else
    log "reusing the Debian 13 root in $root"
fi
flock -s 9  # testing: other test runs may share the root, a rebuild waits

t0=$SECONDS
set +e
in_root --with-checkout /bin/bash -c '
    set -euo pipefail
    cd '"$checkout_in_root"'
    echo "=== FreeCAD $(freecadcmd -c "import FreeCAD; print(\".\".join(FreeCAD.Version()[:3]))" \
        2>/dev/null | tail -n 1) ($(. /etc/os-release; echo "$PRETTY_NAME"), $(python3 -V)):" \
        "${*:-tests/freecad tests/gui} ==="
    tools/setup.sh >/dev/null  # pip needs the network; the tests do not
    [ "$#" -gt 0 ] || set -- tests/freecad tests/gui
    # own network namespace: X displays (abstract sockets) of the host cannot clash with ours
    exec unshare --net tools/run.sh /usr/bin/python3 -m pytest --durations=25 "$@"
' test-freecad1 "$@"
rc=$?
set -e
log "FreeCAD 1.0 tests finished in $((SECONDS - t0)) s (exit $rc)"
exit "$rc"

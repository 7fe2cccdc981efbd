# Shared by scripts/setup and scripts/fsi-env: which route this machine takes and how to run a
# command inside the project's environment. Sourced, not executed.

fsi_package_list() { sed -e 's/#.*//' -e '/^[[:space:]]*$/d' "$1"; }

fsi_os_description() {
    if [ -r /etc/os-release ]; then . /etc/os-release; echo "${PRETTY_NAME:-unknown}"; else uname -s; fi
}

# Prints "native" (Debian 13) or "trixie-root" (Debian 12); fails elsewhere.
fsi_route() {
    [ -r /etc/debian_version ] || return 1
    case "$(cat /etc/debian_version)" in
        13*|trixie*) echo native ;;
        12*) echo trixie-root ;;
        *) return 1 ;;
    esac
}

fsi_root_dir() { echo "${FSI_ROOT:-/var/lib/fsi-trixie}"; }

# The Debian mirror the host's apt already uses (deb822 or one-line sources).
fsi_host_mirror() {
    local uri
    uri=$(grep -hs '^URIs:' /etc/apt/sources.list.d/*.sources | awk '{print $2}' \
          | grep -v security | head -n1)
    [ -n "$uri" ] || uri=$(grep -hs '^deb ' /etc/apt/sources.list | awk '{print $2}' \
          | grep -v security | head -n1)
    echo "${uri:-http://deb.debian.org/debian}"
}

# fsi_in ROOT COMMAND...: run COMMAND natively (ROOT empty) or inside the Debian 13 root, with
# /proc, /dev, /sys, the checkout's parent folder (so ../shared is visible) and the working
# directory bound at their own paths. The mounts live in a private namespace and vanish with it.
fsi_in() {
    local root=$1; shift
    if [ -z "$root" ]; then "$@"; return; fi
    local parent cwd
    parent=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
    cwd=$(pwd)
    unshare --mount --propagation private -- bash -c '
        set -e
        root=$1 parent=$2 cwd=$3; shift 3
        mount -t proc proc "$root/proc"
        mount --rbind /sys "$root/sys"
        mount --rbind /dev "$root/dev"
        for d in "$parent" "$cwd"; do
            [ "$d" != / ] || continue
            mountpoint -q "$root$d" && continue
            case "$d" in "$parent"/*) [ "$parent" != / ] && continue ;; esac
            mkdir -p "$root$d"
            mount --rbind "$d" "$root$d"
        done
        exec chroot "$root" /usr/bin/env -u PYTHONPATH -u PYTHONHOME -u VIRTUAL_ENV \
            PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin HOME=/root \
            /bin/bash -c "cd \"\$0\" && exec \"\$@\"" "$cwd" "$@"
    ' fsi-in "$root" "$parent" "$cwd" "$@"
}

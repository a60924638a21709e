#!/usr/bin/env bash
# The README's two commands on a truly fresh Debian 12 (bookworm) system, as a new user runs them.
#
#   sudo tools/fresh-system-test.sh [--root DIR] [--mirror URL] [--keep]
#
# Builds a pristine Debian 12 root with debootstrap (variant minbase: only the packages of priority
# required plus apt, fewer than a default installation has, so nothing the project forgot to install
# can be there by luck), clones this repository's committed HEAD into it, and runs the two commands
# of the README's "Two commands" section inside it with chroot, each from the same clone (the second
# reuses the first's build folder, as a user's second command would), printing each command's exit
# status and time. Needs root, debootstrap and network access to a Debian mirror (Debian's archive
# only); it downloads a base system (about 100 MB), so .ci/run does not run it. The root is deleted
# afterwards unless --keep is given. Exit status: 0 when both commands passed.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
mirror=http://deb.debian.org/debian
root=""
keep=0
while (($#)); do
  case $1 in
    --root) root=$2; shift 2 ;;
    --mirror) mirror=$2; shift 2 ;;
    --keep) keep=1; shift ;;
    -h|--help) sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "fresh-system-test: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ $(id -u) -eq 0 ]] || { echo "fresh-system-test: must run as root (debootstrap, chroot)" >&2; exit 2; }
command -v debootstrap >/dev/null || { echo "fresh-system-test: needs debootstrap (apt-get install debootstrap)" >&2; exit 2; }
[[ -n $root ]] || root=$(mktemp -d /var/tmp/wri-fresh.XXXXXX)
[[ -z $(ls -A "$root" 2>/dev/null) ]] || { echo "fresh-system-test: $root is not empty: give a new folder" >&2; exit 2; }

# The README's two commands, exactly as printed: the first two lines starting `bash .ci/deps` in its
# "Two commands" section.
mapfile -t commands < <(sed -n '/^## Two commands/,/^## /p' "$top/README.md" | grep '^bash \.ci/deps' | head -2)
((${#commands[@]} == 2)) || { echo "fresh-system-test: README.md's 'Two commands' section does not hold two commands" >&2; exit 2; }

mounted=()
cleanup() {
  local i
  for ((i = ${#mounted[@]} - 1; i >= 0; i--)); do
    umount "${mounted[i]}" 2>/dev/null || umount -l "${mounted[i]}" 2>/dev/null || true
  done
  if ((keep)); then
    echo "fresh-system-test: the root is kept in $root"
  elif grep -qF " $root/" /proc/mounts; then   # never delete through a mount that is still there
    echo "fresh-system-test: something is still mounted below $root; not deleting it" >&2
  else
    rm -rf "$root"
  fi
}
trap cleanup EXIT

stamp() { date -u +%H:%M:%S; }
echo "[$(stamp)] debootstrap --variant=minbase bookworm $root $mirror"
t0=$(date +%s)
debootstrap --variant=minbase bookworm "$root" "$mirror" > "$root.debootstrap.log" 2>&1 ||
  { echo "fresh-system-test: debootstrap failed, see $root.debootstrap.log" >&2; tail -5 "$root.debootstrap.log" >&2; exit 3; }
rm -f "$root.debootstrap.log"
echo "[$(stamp)] base system ready in $(( $(date +%s) - t0 )) s: $(chroot "$root" dpkg-query -W -f='.\n' | wc -l) packages"
# The sources of a default Debian 12 installation (updates and security as well as the release).
security=${mirror%/debian}/debian-security
cat > "$root/etc/apt/sources.list" <<EOF
deb $mirror bookworm main
deb $mirror bookworm-updates main
deb $security bookworm-security main
EOF
cp /etc/resolv.conf "$root/etc/resolv.conf"
# The new system's own /dev (debootstrap made its device nodes), never a bind mount of the host's:
# whatever runs inside must not be able to remove or replace the host's /dev/null.
for d in null:1:3 zero:1:5 full:1:7 random:1:8 urandom:1:9 tty:5:0; do
  IFS=: read -r name major minor <<<"$d"
  [[ -c $root/dev/$name ]] || { rm -f "$root/dev/$name"; mknod -m 666 "$root/dev/$name" c "$major" "$minor"; }
done
mkdir -p "$root/dev/pts" "$root/dev/shm"
mount -t proc proc "$root/proc" && mounted+=("$root/proc")
mount -t sysfs sys "$root/sys" && mounted+=("$root/sys")
mount -t devpts -o newinstance,ptmxmode=0666 devpts "$root/dev/pts" && mounted+=("$root/dev/pts")
mount -t tmpfs -o mode=1777 shm "$root/dev/shm" && mounted+=("$root/dev/shm")

# A clean clone of what is committed (the user's clone), owned by root inside the new system.
git clone -q --no-hardlinks "$top" "$root/root/wri"
echo "[$(stamp)] cloned $(git -C "$top" rev-parse --short HEAD) into /root/wri"

status=0
summary=()
for i in 0 1; do
  cmd=${commands[i]}
  echo "[$(stamp)] command $((i + 1)): $cmd"
  t0=$(date +%s)
  set +e
  chroot "$root" /usr/bin/env -i HOME=/root LANG=C.UTF-8 TERM=dumb \
    PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
    /bin/bash -c "cd /root/wri && $cmd" > "$root/command$((i + 1)).log" 2>&1
  rc=$?
  set -e
  dt=$(( $(date +%s) - t0 ))
  echo "[$(stamp)] command $((i + 1)) exit $rc after ${dt} s; its last lines:"
  tail -n 12 "$root/command$((i + 1)).log" | sed 's/^/    /'
  summary+=("command $((i + 1)): exit $rc in $((dt / 60)) min $((dt % 60)) s")
  ((rc == 0)) || status=1
done
echo "fresh-system-test on Debian $(cat "$root/etc/debian_version") (minbase), commit $(git -C "$root/root/wri" rev-parse --short HEAD):"
printf '  %s\n' "${summary[@]}"
exit $status

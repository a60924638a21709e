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
  local m
  for ((i = ${#mounted[@]} - 1; i >= 0; i--)); do umount -l "${mounted[i]}" 2>/dev/null || true; done
  if ((keep)); then echo "fresh-system-test: the root is kept in $root"; else rm -rf "$root"; fi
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
for m in proc sys dev dev/pts; do
  mkdir -p "$root/$m"
  case $m in
    proc) mount -t proc proc "$root/proc" ;;
    sys) mount -t sysfs sys "$root/sys" ;;
    *) mount --bind "/$m" "$root/$m" ;;
  esac
  mounted+=("$root/$m")
done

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
echo "fresh-system-test on Debian $(cat "$root/etc/debian_version") (minbase), commit $(git -C "$top" rev-parse --short HEAD):"
printf '  %s\n' "${summary[@]}"
exit $status

#!/usr/bin/env bash
# Checks that .ci/deps installs everything the build read and every program the build, the tests and
# the scripts run, so that a fresh Debian 12 machine gets it too (a machine with a package installed
# by hand hides a missing one until a user's machine fails).
#
#   tools/check-deps.sh BUILD_DIR [BUILD_DIR ...]      (after building; .ci/run calls it)
#
# Headers: every file outside this repository that the compiler read for any object of the given
# build folders (the -MD dependency files CMake keeps beside the objects), plus every `#include <...>`
# written in the repository that no build compiled (resolved through the compiler's search path).
# Libraries: those the link lines name by path (imported targets such as libfftw3.so, libgtest.a).
# Programs: the compilers, cmake, ctest, make and pkg-config that each build folder was configured
# with, every `command -v NAME` in the sources and scripts, and the programs the README's commands
# and .ci/run call by name.
# Each file is traced to its Debian package (dpkg -S); the check fails, naming file and package,
# unless the package is in .ci/deps, is pulled in by one that is (Depends/Pre-Depends, recursively),
# or has Priority: required (present on every Debian system, debootstrap's minbase included).
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
(($#)) || { echo "usage: tools/check-deps.sh BUILD_DIR [BUILD_DIR ...]" >&2; exit 2; }
for b in "$@"; do
  [[ -f $b/CMakeCache.txt ]] || { echo "check-deps: $b is not a configured build folder (no CMakeCache.txt)" >&2; exit 2; }
done
command -v dpkg-query >/dev/null && command -v apt-cache >/dev/null ||
  { echo "check-deps: needs dpkg and apt-cache (a Debian system)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# --- what .ci/deps provides: its packages and everything they depend on -------------------------
mapfile -t listed < <(bash "$top/.ci/deps" --list)
((${#listed[@]})) || { echo "check-deps: .ci/deps --list printed no packages" >&2; exit 2; }
apt-cache depends --recurse --no-recommends --no-suggests --no-conflicts --no-breaks --no-replaces \
  --no-enhances "${listed[@]}" 2>/dev/null | grep -v '^ ' | tr -d '<>' | sed 's/:.*//' | sort -u > "$work/closure"
printf '%s\n' "${listed[@]}" >> "$work/closure"
sort -u -o "$work/closure" "$work/closure"
dpkg-query -W -f='${Package} ${Priority}\n' | awk '$2 == "required" {print $1}' | sort -u > "$work/required"

# --- headers ------------------------------------------------------------------------------------
# Dependency files: "obj: dep dep \" lines; keep absolute paths outside the repository and builds.
for b in "$@"; do
  find "$b" -name '*.o.d' -print0 | xargs -0 -r cat
done | tr ' \\' '\n\n' | grep '^/' | sed 's/:$//' | sort -u > "$work/read.raw"
builds=()
for b in "$@"; do builds+=("$(cd "$b" && pwd)"); done
realpath -ms -- $(cat "$work/read.raw") | while read -r n; do
  [[ $n == "$top"/* ]] && continue
  for bb in "${builds[@]}"; do [[ $n == "$bb"/* ]] && continue 2; done
  echo "$n"
done | sort -u > "$work/read"
if [[ ! -s $work/read ]]; then
  echo "check-deps: the build folders hold no dependency files of compiled objects: build first" >&2
  exit 2
fi
# Written includes that no build compiled: resolve them on the compiler's search path.
cxx=$(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$1/CMakeCache.txt")
mapfile -t search < <(echo | "$cxx" -xc++ -E -v - 2>&1 >/dev/null |
  sed -n '/#include <...> search starts here:/,/End of search list./p' | sed '1d;$d;s/^ *//')
search+=(/usr/include/eigen3)
while IFS=: read -r src line inc; do
  h=$(sed -E 's/.*<([^>]+)>.*/\1/' <<<"$inc")
  # a header of the repository itself (a module's include/ folder or beside the source)
  [[ -e $(dirname "$src")/$h ]] && continue
  compgen -G "$top/*/include/$h" >/dev/null && continue
  grep -q "/$h\$" "$work/read" && continue
  found=""
  for d in "${search[@]}"; do [[ -e $d/$h ]] && { found=$(realpath -ms "$d/$h"); break; }; done
  if [[ -z $found ]]; then
    echo "MISSING <$h> (${src#"$top"/}:$line) is not on this machine's include path" >> "$work/problems"
  else
    echo "$found" >> "$work/read"
  fi
done < <(cd "$top" && grep -rnE '^\s*#\s*include\s*<[^>]+>' --include='*.cpp' --include='*.hpp' --include='*.h' \
           --include='*.cc' --exclude-dir=build --exclude-dir='build-*' --exclude-dir=.git . | sed "s|^\./|$top/|" |
           awk -F: '{ h = $0; sub(/.*</, "", h); sub(/>.*/, "", h); if (!(h in s)) { s[h] = 1; print } }')

# --- libraries linked by path (CMake writes imported targets' libraries as absolute paths) -------
for b in "$@"; do
  find "$b" -name link.txt -print0 | xargs -0 -r grep -hoE '(^| )/[^ ]+\.(so|a)( |$)'
done | tr -d ' ' | sort -u | while read -r l; do
  n=$(realpath -ms "$l")
  [[ $n == "$top"/* ]] && continue
  for bb in "${builds[@]}"; do [[ $n == "$bb"/* ]] && continue 2; done
  echo "$n"
done >> "$work/read"

# --- programs -----------------------------------------------------------------------------------
: > "$work/programs"
for b in "$@"; do
  sed -nE 's/^(CMAKE_CXX_COMPILER|CMAKE_COMMAND|CMAKE_CTEST_COMMAND|CMAKE_MAKE_PROGRAM|PKG_CONFIG_EXECUTABLE|WRI_GNUPLOT):[A-Z]*=(.+)$/\2/p' \
    "$b/CMakeCache.txt" >> "$work/programs"
done
{
  cd "$top"
  # (not tools/check-deps.sh itself, nor tools/fresh-system-test.sh: that one runs on the host that
  # builds the fresh root, and checks for its own tools, debootstrap and chroot)
  grep -rhoE 'command -v [a-z0-9_.+-]+' --exclude-dir=build --exclude-dir='build-*' --exclude-dir=.git \
    --exclude=check-deps.sh --exclude=fresh-system-test.sh \
    apps tests tools .ci core hbm iterative ruzicka validation 2>/dev/null | awk '{print $3}'
  printf '%s\n' bash cmake ctest gnuplot   # the README's commands and what the tests draw with
  sed -nE 's/.*CMAKE_CXX_COMPILER=([A-Za-z0-9_.+-]+).*/\1/p' .ci/run
} | sort -u | while read -r p; do
  path=$(command -v "$p" || true)
  if [[ -z $path ]]; then
    echo "MISSING program '$p' (called by the tests or scripts) is not installed" >> "$work/problems"
  else
    echo "$path" >> "$work/programs"
  fi
done
while read -r p; do
  [[ -n $p && $p != *-NOTFOUND ]] || continue
  # a cache may hold a program by name (CMAKE_CXX_COMPILER:UNINITIALIZED=clang++ after a -D on the
  # command line): the one on PATH is the one the build ran
  [[ $p == */* ]] || p=$(command -v "$p" || echo "$p")
  realpath -e "$p" >> "$work/read"
done < "$work/programs"
sort -u -o "$work/read" "$work/read"

# --- trace each file to its package -------------------------------------------------------------
# One pass over dpkg's file lists (dpkg -S per file would read the database once per file). dpkg
# records paths as packaged: each file is looked up as written, with symlinks resolved, and in the
# merged-/usr spelling (/usr/lib/x <-> /lib/x); the first spelling with an owner counts.
realpath -m -- $(cat "$work/read") > "$work/resolved"
paste "$work/read" "$work/resolved" | while IFS=$'\t' read -r f r; do
  printf '%s\t%s\n' "$f" "$f" "$f" "$r" "$f" "${f#/usr}" "$f" "/usr$f"
done > "$work/spellings"
cut -f2 "$work/spellings" | sort -u > "$work/paths"
grep -F -x -f "$work/paths" /var/lib/dpkg/info/*.list 2>/dev/null |
  sed -E 's|^/var/lib/dpkg/info/([^:/]+)(:[a-z0-9]+)?\.list:|\1\t|' > "$work/owners" || true
awk -F'\t' 'NR == FNR { if (!($2 in own)) own[$2] = $1; next }
             !($1 in done) && ($2 in own) { done[$1] = own[$2] }
             { files[$1] = 1 }
             END { for (f in files) print f "\t" ((f in done) ? done[f] : "") }' \
  "$work/owners" "$work/spellings" | sort > "$work/owned"
n_files=$(wc -l < "$work/owned")
declare -A seen_pkg
while IFS=$'\t' read -r f p; do
  if [[ -z $p ]]; then
    echo "UNOWNED $f belongs to no Debian package (installed by hand? it will be missing on a fresh machine)" >> "$work/problems"
    continue
  fi
  seen_pkg[$p]=1
  grep -qx "$p" "$work/closure" && continue
  grep -qx "$p" "$work/required" && continue
  echo "NOT-IN-DEPS $p $f" >> "$work/problems"
done < "$work/owned"

if [[ -s $work/problems ]]; then
  echo "check-deps: FAILED - a fresh Debian 12 machine would miss what the build or the tests use:" >&2
  # one line per package is enough to act on; the first file of each names where it is used
  sort "$work/problems" | awk '
    $1 == "NOT-IN-DEPS" { if (!($2 in s)) { s[$2] = 1; n[$2] = $3 } else c[$2]++; next }
    { print "  " $0 }
    END { for (p in s) printf "  NOT-IN-DEPS %s comes from package %s%s, which .ci/deps neither installs nor pulls in: add %s to .ci/deps\n", n[p], p, (c[p] ? " (and " c[p] " more of its files)" : ""), p }' >&2
  exit 1
fi
echo "check-deps: ok - ${n_files} headers, libraries and programs from ${#seen_pkg[@]} Debian packages, all installed by .ci/deps" \
     "(${#listed[@]} listed, $(wc -l < "$work/closure") with their dependencies) or part of every Debian system:"
printf '%s\n' "${!seen_pkg[@]}" | sort | tr '\n' ' ' | fold -s -w 100 | sed 's/^/  /'
echo

#!/usr/bin/env bash
# CI stage, runnable by hand: builds the Debian package of an existing build and checks it.
#
#   bash scripts/ci-package.sh [--no-install] [BUILD_DIR]     (BUILD_DIR default: build)
#
#  1. cpack -G DEB in BUILD_DIR (the .deb stays there);
#  2. dpkg -x into a fresh temporary folder: the extracted usr/bin/geardyn, run from outside the
#     source tree without GEARDYN_DATA_DIR, must read the bundled model from the extracted
#     usr/share/geardyn; every command's man page is there and renders with man -l; the
#     completion passes tests/completion_test.sh;
#  3. as root (unless --no-install): dpkg -i, geardyn modes and man geardyn-sweep from the system,
#     then dpkg -r, always (trap), also after a failure.
# One line per check; stops at the first failure with its output and exit status 1.
# Needs (Debian): dpkg-dev and file (cpack's dpkg-shlibdeps), man-db (man), help2man for the
# build's man pages; bash-completion for the optional check that bash-completion loads it.
set -uo pipefail

repo=$(cd "$(dirname "$0")/.." && pwd)
install=1
if [[ ${1-} == --no-install ]]; then install=0; shift; fi
build=${1:-$repo/build}
[[ -d $build ]] && build=$(cd "$build" && pwd)
start=$SECONDS
checks=0
tmp=
installed=0

# After a failure while the package is installed: remove it all the same.
cleanup() {
  if ((installed)); then
    if dpkg -r geardyn >"$tmp/dpkg-r.log" 2>&1; then
      echo "ci-package: removed the package again (dpkg -r geardyn)"
    else
      echo "ci-package: FAIL: dpkg -r geardyn"; sed 's/^/    /' "$tmp/dpkg-r.log"
    fi
  fi
  [[ -n $tmp ]] && rm -rf "$tmp"
}
trap cleanup EXIT

fail() {
  echo "ci-package: FAIL: $1"
  [[ -n ${2-} && -s $2 ]] && tail -n 40 "$2" | sed 's/^/    /'
  exit 1
}
ok() {
  checks=$((checks + 1))
  echo "ci-package: ok: $1"
}
# check DESCRIPTION COMMAND...: runs COMMAND, output to $log; a failure stops with that output.
check() {
  local what=$1
  shift
  "$@" >"$log" 2>&1 || fail "$what" "$log"
  ok "$what"
}

[[ -f $build/CPackConfig.cmake ]] || fail "$build is not a configured geardyn build (no CPackConfig.cmake)"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/geardyn-ci-package.XXXXXX")
tmp=$(cd "$tmp" && pwd -P)
log=$tmp/check.log

# 1. The package.
(cd "$build" && cpack -G DEB) >"$tmp/cpack.log" 2>&1 || fail "cpack -G DEB in $build" "$tmp/cpack.log"
deb=$(sed -n 's/^CPack: - package: \(.*\.deb\) generated\.$/\1/p' "$tmp/cpack.log" | tail -n 1)
[[ -n $deb && -f $deb ]] || fail "cpack -G DEB wrote no .deb" "$tmp/cpack.log"
ok "cpack -G DEB: $deb ($(du -k "$deb" | cut -f1) KiB)"
depends=$(dpkg-deb -f "$deb" Depends)
[[ $depends == *libsundials* && $depends == *libc6* ]] ||
  fail "Depends lacks the shared libraries (dpkg-shlibdeps): '$depends'"
ok "Depends computed by dpkg-shlibdeps: $depends"

# 2. The extracted package.
root=$tmp/root
check "dpkg -x into a fresh folder" dpkg -x "$deb" "$root"
bin=$root/usr/bin/geardyn
[[ -x $bin ]] || fail "the package has no usr/bin/geardyn"
version=$(dpkg-deb -f "$deb" Version)
[[ $("$bin" --version) == "geardyn $version" ]] || fail "geardyn --version says '$("$bin" --version)', the package $version"
ok "usr/bin/geardyn --version matches the package version $version"

# The bundled model must come from the extracted share/geardyn: run from outside the source tree,
# without GEARDYN_DATA_DIR, and read the path geardyn reports.
data=$root/usr/share/geardyn
(cd "$tmp" && env -u GEARDYN_DATA_DIR "$bin" modes) >"$log" 2>&1 || fail "extracted geardyn modes" "$log"
reported=$(sed -n 's/^model: [^ ]* (\(.*\))$/\1/p' "$log" | head -n 1)
[[ $reported == "$data/paper2022.toml" ]] ||
  fail "extracted geardyn modes read '$reported', not the installed $data/paper2022.toml" "$log"
grep -q '^ *2 .* no ' "$log" || fail "extracted geardyn modes printed no elastic mode" "$log"
ok "extracted geardyn modes reads the extracted data: $reported"

# Man pages: geardyn.1 and one per command, each rendering with its name and synopsis.
man_dir=$root/usr/share/man/man1
mapfile -t commands < <("$bin" --list-commands | cut -f1)
((${#commands[@]} > 0)) || fail "geardyn --list-commands printed nothing"
n=0
for page in geardyn "${commands[@]/#/geardyn-}"; do
  f=$man_dir/$page.1.gz
  [[ -f $f ]] || fail "no man page $page.1.gz in the package (help2man missing at build time?)"
  MANWIDTH=100 man -l "$f" >"$log" 2>"$tmp/man.err" || fail "man -l $page.1.gz" "$tmp/man.err"
  ! grep -qi 'warning' "$tmp/man.err" || fail "man -l $page.1.gz: groff warns" "$tmp/man.err"
  synopsis="geardyn ${page#geardyn-}"
  [[ $page == geardyn ]] && synopsis="geardyn COMMAND"
  if ! grep -q '^NAME' "$log" || ! grep -q "^ *$synopsis" "$log"; then
    fail "man -l $page.1.gz: no NAME or '$synopsis'" "$log"
  fi
  n=$((n + 1))
done
ok "$n man pages (geardyn and geardyn-COMMAND for ${#commands[@]} commands) render with man -l"

completion=$root/usr/share/bash-completion/completions/geardyn
[[ -f $completion ]] || fail "no bash completion usr/share/bash-completion/completions/geardyn"
check "bash completion (tests/completion_test.sh)" bash "$repo/tests/completion_test.sh" "$completion" "$bin"

# 3. Installed on the system.
if ((!install)); then
  echo "ci-package: skipped: dpkg -i (--no-install)"
elif ((EUID != 0)); then
  echo "ci-package: skipped: dpkg -i (not root)"
elif dpkg-query -W -f '${Status}' geardyn 2>/dev/null | grep -q 'install ok installed'; then
  echo "ci-package: skipped: dpkg -i (a geardyn package is installed already; dpkg -r geardyn first)"
elif [[ -e /usr/bin/geardyn ]]; then
  echo "ci-package: skipped: dpkg -i (/usr/bin/geardyn exists and belongs to no package)"
else
  installed=1
  check "dpkg -i $(basename "$deb")" dpkg -i "$deb"
  sys_bin=$(cd "$tmp" && command -v geardyn)
  [[ $sys_bin == /usr/bin/geardyn ]] || fail "geardyn on PATH is '$sys_bin', not /usr/bin/geardyn"
  (cd "$tmp" && env -u GEARDYN_DATA_DIR geardyn modes) >"$log" 2>&1 || fail "geardyn modes (system)" "$log"
  reported=$(sed -n 's/^model: [^ ]* (\(.*\))$/\1/p' "$log" | head -n 1)
  [[ $reported == /usr/share/geardyn/paper2022.toml ]] || fail "geardyn modes (system) read '$reported'" "$log"
  ok "geardyn modes (system) reads $reported"
  if [[ ! -f /usr/share/man/man1/geardyn-sweep.1.gz ]]; then
    why=""
    excl=$(grep -hs 'path-exclude.*/usr/share/man' /etc/dpkg/dpkg.cfg.d/* | head -n 1)
    [[ -z $excl ]] || why=" (dpkg is told to leave man pages out: \"$excl\" in /etc/dpkg/dpkg.cfg.d)"
    fail "dpkg -i installed no /usr/share/man/man1/geardyn-sweep.1.gz$why"
  fi
  MANWIDTH=100 man geardyn-sweep >"$log" 2>&1 || fail "man geardyn-sweep (system)" "$log"
  if ! grep -q 'GEARDYN-SWEEP' "$log" || ! grep -q -- '--param' "$log"; then
    fail "man geardyn-sweep (system): not the sweep page" "$log"
  fi
  ok "man geardyn-sweep (system)"
  # The Python module, when the build has one: the system interpreter imports it from the package
  # (not the build tree) and it reads the installed models.
  py_so=$(dpkg -L geardyn | grep -E '/geardyn/_core\..*\.so$' | head -n 1 || true)
  if [[ -n $py_so ]]; then
    py=$(sed -n 's/^Python3_EXECUTABLE:[A-Z]*=//p' "$build/CMakeCache.txt")
    (cd "$tmp" && env -u PYTHONPATH -u GEARDYN_DATA_DIR "$py" -c '
import geardyn
m = geardyn.Model.bundled()
r = m.simulate(solver="exact", t_end=0.01)
print(geardyn.__file__, m.source, len(r))') >"$log" 2>&1 || fail "python3 -c 'import geardyn' (system)" "$log"
    read -r py_file py_model _ <"$log"
    [[ $py_file == "$(dirname "$py_so")/__init__.py" && $py_model == /usr/share/geardyn/paper2022.toml ]] ||
      fail "the installed Python module: imported $py_file, read $py_model" "$log"
    ok "the installed Python module ($(dirname "$py_so")) simulates /usr/share/geardyn/paper2022.toml"
  else
    echo "ci-package: skipped: the Python module (the build has none)"
  fi
  if [[ -r /usr/share/bash-completion/bash_completion ]]; then
    check "bash-completion loads the installed completion" bash -c \
      '. /usr/share/bash-completion/bash_completion && __load_completion geardyn && complete -p geardyn | grep -q -- "-F _geardyn"'
  else
    echo "ci-package: skipped: bash-completion loading the completion (package bash-completion not installed)"
  fi
fi

if ((installed)); then
  installed=0
  check "dpkg -r geardyn (removed again)" dpkg -r geardyn
  [[ ! -e /usr/bin/geardyn ]] || fail "dpkg -r geardyn left /usr/bin/geardyn"
fi

echo "ci-package: all $checks checks passed in $((SECONDS - start)) s"

#!/usr/bin/env bash
# Build step (cmake/manpages_completion.cmake): writes the man pages geardyn.1 and geardyn-COMMAND.1
# for every command from the help texts of the built CLI, with help2man.
#
#   gen_manpages.sh GEARDYN HELP2MAN OUT_DIR MAIN_INCLUDE
#
# The commands come from `geardyn --list-commands` (the command table in cli/main.cpp), each page's
# text from `geardyn [COMMAND] --help`, the version from `geardyn --version`. OUT_DIR gets the plain
# pages (man -l OUT_DIR/geardyn-sweep.1) and man1/*.1.gz, the gzip -9n copies that are installed.
# MAIN_INCLUDE is help2man include material for geardyn.1 (ENVIRONMENT, FILES).
set -euo pipefail

geardyn=$1 help2man=$2 out=$3 main_include=$4

version_line=$("$geardyn" --version)
version=${version_line##* }
commands=$("$geardyn" --list-commands)
[[ -n $commands ]] || { echo "gen_manpages.sh: '$geardyn --list-commands' printed no command" >&2; exit 1; }

rm -rf "$out"
mkdir -p "$out/man1" "$out/src"

# help2man finds the SYNOPSIS in lines "Usage: ..." and "   or: ...", one line each: the CLI
# writes "usage:", wraps a long usage onto indented lines and lists a command's alternative forms
# on indented "geardyn ..." lines. Any other indented text after a usage line or an unindented
# line continues that line.
normalise_help() {
  awk '
    function flush() { if (have) print buf; have = 0 }
    /^usage: / { flush(); buf = "Usage: " substr($0, 8); have = 1; usage = 1; next }
    usage && /^ +geardyn / { flush(); sub(/^ +/, ""); buf = "   or: " $0; have = 1; next }
    have && /^    +[^ -]/ && (usage || buf ~ /^[^ ]/) { sub(/^ +/, ""); buf = buf " " $0; next }
    { flush(); usage = 0; buf = $0; have = 1 }
    END { flush() }'
}

# page NAME SUMMARY HELP_COMMAND... : writes OUT_DIR/NAME.1 and man1/NAME.1.gz.
page() {
  local name=$1 summary=$2
  shift 2
  "$@" --help | normalise_help >"$out/src/$name.help"
  # help2man reads the help through `cat FILE` (its --help-option is pasted after the program).
  local -a extra=()
  if [[ $name == geardyn ]]; then
    extra=(--include="$main_include" --include="$out/src/see-also-main.h2m")
  else
    # The summary opens DESCRIPTION (help2man puts include material before the help text).
    printf '[DESCRIPTION]\n.B geardyn %s\n\\&\\(em %s.\nExit statuses, the bundled models and\n.B GEARDYN_DATA_DIR\nare described in\n.BR geardyn (1).\n' \
      "${name#geardyn-}" "$summary" >"$out/src/$name.h2m"
    extra=(--include="$out/src/$name.h2m" --include="$out/src/see-also-command.h2m")
  fi
  LC_ALL=C.UTF-8 "$help2man" --no-info --locale=C.UTF-8 --section=1 \
    --name="$summary" --version-string="$name $version" --source="geardyn $version" \
    --manual="geardyn manual" "${extra[@]}" \
    --help-option="'$out/src/$name.help'" --output="$out/$name.1" cat
  gzip -9n -c "$out/$name.1" >"$out/man1/$name.1.gz"
}

{
  echo "[SEE ALSO]"
  sep=""
  while IFS=$'\t' read -r cmd _; do
    printf '%s.BR geardyn\\-%s (1)' "$sep" "$cmd"
    sep=$',\n'
  done <<<"$commands"
  printf '\n.PP\nThe full documentation is README.md in the geardyn sources.\n'
} >"$out/src/see-also-main.h2m"
printf '[SEE ALSO]\n.BR geardyn (1)\n' >"$out/src/see-also-command.h2m"

main_summary=$("$geardyn" --help | sed -n '1s/^[^—]*— *//p')
page geardyn "${main_summary:-time-domain dynamics of geared torsional drivetrains}" "$geardyn"
n=1
while IFS=$'\t' read -r cmd summary; do
  page "geardyn-$cmd" "$summary" "$geardyn" "$cmd"
  n=$((n + 1))
done <<<"$commands"
echo "gen_manpages.sh: $n man pages in $out"

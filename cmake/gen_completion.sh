#!/usr/bin/env bash
# Build step (cmake/manpages_completion.cmake): writes the bash completion of geardyn from the
# built CLI — the commands from `geardyn --list-commands` (the command table in cli/main.cpp),
# each one's options and positional arguments from `geardyn COMMAND --list-options` — and the
# completion logic in TEMPLATE (cmake/geardyn-completion.bash.in, line @GEARDYN_COMPLETION_DATA@).
#
#   gen_completion.sh GEARDYN TEMPLATE OUT
set -euo pipefail

geardyn=$1 template=$2 out=$3

mapfile -t commands < <("$geardyn" --list-commands | cut -f1)
((${#commands[@]} > 0)) || { echo "gen_completion.sh: '$geardyn --list-commands' printed no command" >&2; exit 1; }

mkdir -p "$(dirname "$out")"
data=$(mktemp)
trap 'rm -f "$data" "$out.tmp"' EXIT
{
  echo "_geardyn_commands='${commands[*]}'"
  echo
  echo "# Sets opts (every option), flags (those without a value) and args (the positional arguments"
  echo "# in order; a trailing ... repeats) for command \$1, in variables the caller declared."
  echo "_geardyn_spec() {"
  echo "  case \$1 in"
  for cmd in "${commands[@]}"; do
    "$geardyn" "$cmd" --list-options | awk -F'\t' -v cmd="$cmd" -v q="'" '
      $1 == "option" { opts = opts sep_o $2; sep_o = " "; if ($3 == "flag") { flags = flags sep_f $2; sep_f = " " } }
      $1 == "positional" { args = args sep_a $2 ($3 == "many" ? "..." : ""); sep_a = " " }
      END { printf "    %s) opts=%s%s%s flags=%s%s%s args=%s%s%s ;;\n", cmd, q, opts, q, q, flags, q, q, args, q }'
  done
  echo "    *) return 1 ;;"
  echo "  esac"
  echo "}"
  echo
  echo "# The values of option or positional argument \$2 of command \$1 whose help starts with a list"
  echo "# \"a | b | c\"."
  echo "_geardyn_choices() {"
  echo "  case \"\$1 \$2\" in"
  for cmd in "${commands[@]}"; do
    "$geardyn" "$cmd" --list-options | awk -F'\t' -v cmd="$cmd" -v q="'" '
      ($1 == "option" || $1 == "positional") && match($4, /^[a-z0-9-]+( \| [a-z0-9-]+)+/) {
        values = substr($4, 1, RLENGTH); gsub(/ \| /, " ", values)
        printf "    %s%s %s%s) echo %s%s%s ;;\n", q, cmd, $2, q, q, values, q
      }'
  done
  echo "  esac"
  echo "}"
} >"$data"

grep -q '^@GEARDYN_COMPLETION_DATA@$' "$template" || { echo "gen_completion.sh: no @GEARDYN_COMPLETION_DATA@ line in $template" >&2; exit 1; }
awk -v data="$data" '$0 == "@GEARDYN_COMPLETION_DATA@" { while ((getline line < data) > 0) print line; next } { print }' \
  "$template" >"$out.tmp"
bash -n "$out.tmp"
mv "$out.tmp" "$out"
echo "gen_completion.sh: completion of ${#commands[@]} commands in $out"

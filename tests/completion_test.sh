#!/usr/bin/env bash
# The bash completion of geardyn, non-interactively: sources COMPLETION, sets COMP_WORDS and
# COMP_CWORD as bash would (a word is split at "=" and ":"), calls the completion function and
# checks COMPREPLY. With GEARDYN, the commands offered must be exactly its --list-commands.
#
#   bash tests/completion_test.sh COMPLETION [GEARDYN]
#
# Prints one line per failed check and a summary line; exit status 1 on any failure.
set -uo pipefail

completion=${1:?usage: completion_test.sh COMPLETION [GEARDYN]}
geardyn=${2:-}
completion=$(cd "$(dirname "$completion")" && pwd)/$(basename "$completion")
[[ -z $geardyn ]] || geardyn=$(cd "$(dirname "$geardyn")" && pwd)/$(basename "$geardyn")

# shellcheck source=/dev/null
source "$completion" || { echo "completion_test: cannot source $completion"; exit 1; }
fn=$(complete -p geardyn 2>/dev/null | sed -n 's/.*-F \([^ ]*\) .*/\1/p')
[[ -n $fn ]] || { echo "completion_test: $completion registers no 'complete -F FUNCTION geardyn'"; exit 1; }

scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
cd "$scratch" && touch gear.toml other.toml response.csv notes.txt && mkdir models

failures=0 checks=0
# complete WORD... : COMPREPLY for the command line "geardyn WORD...", the last word being the one
# completed; printed sorted, one per line.
complete_line() {
  COMP_WORDS=(geardyn "$@")
  COMP_CWORD=$#
  COMP_LINE="geardyn $*"
  COMP_POINT=${#COMP_LINE}
  COMPREPLY=()
  "$fn" geardyn "${COMP_WORDS[COMP_CWORD]}" "${COMP_WORDS[COMP_CWORD - 1]}"
  printf '%s\n' "${COMPREPLY[@]}" | sed '/^$/d' | sort
}
# expect "WORDS" EXPECTED... : COMPREPLY must be exactly EXPECTED (any order).
expect() {
  local line=$1
  shift
  local -a words
  read -r -a words <<<"$line"
  [[ -z $line || $line == *" " ]] && words+=("")
  local got want
  got=$(complete_line "${words[@]}" | tr '\n' ' ')
  want=$(printf '%s\n' "$@" | sed '/^$/d' | sort | tr '\n' ' ')
  checks=$((checks + 1))
  if [[ $got != "$want" ]]; then
    echo "FAIL: geardyn ${line}<TAB> -> [${got% }], expected [${want% }]"
    failures=$((failures + 1))
  fi
}
# contains "WORDS" WANTED... / lacks "WORDS" UNWANTED... : COMPREPLY includes / excludes each.
contains() {
  local line=$1 w got
  shift
  local -a words
  read -r -a words <<<"$line"
  [[ -z $line || $line == *" " ]] && words+=("")
  got=" $(complete_line "${words[@]}" | tr '\n' ' ')"
  for w in "$@"; do
    checks=$((checks + 1))
    if [[ $w == !* ]]; then
      [[ $got != *" ${w#!} "* ]] || { echo "FAIL: geardyn ${line}<TAB> offers ${w#!}"; failures=$((failures + 1)); }
    else
      [[ $got == *" $w "* ]] || { echo "FAIL: geardyn ${line}<TAB> -> [${got# }], missing $w"; failures=$((failures + 1)); }
    fi
  done
}

# Commands.
if [[ -n $geardyn ]]; then
  # shellcheck disable=SC2046
  expect "" $("$geardyn" --list-commands | cut -f1) --help --version
else
  contains "" modes simulate sweep merge plot --help --version
fi
expect "sw" sweep
expect "--v" --version
# Options of a command, and only its own.
contains "sweep --" --param --points --shard --threads --out --json --timings --set --model --help '!--contact'
expect "sweep --th" --threads
expect "modes --c" --contact
expect "nosuch --" ""
# A model: *.toml files and folders, as an argument, after --model, --model=, after a flag and
# after an option's value (--set KEY=VALUE is split by bash).
expect "modes " gear.toml other.toml models
expect "simulate g" gear.toml
expect "sweep --model " gear.toml other.toml models
expect "sweep --model = " gear.toml other.toml models
expect "sweep --model = o" other.toml
expect "sweep --json " gear.toml other.toml models
expect "sweep --set mesh.main.damping_ratio = 0.1 " gear.toml other.toml models
expect "sweep --param k = 0 : 1 : 5 --threads 2 " gear.toml other.toml models
expect "sweep gear.toml " ""
# Nothing inside a KEY=VALUE or KEY=A:B:N word.
expect "sweep --set k = " ""
expect "sweep --param k = 0 : " ""
# Other values: files.
expect "sweep --out r" response.csv
expect "sweep --out = n" notes.txt
expect "merge all.csv " gear.toml other.toml response.csv notes.txt models
expect "merge all.csv a.csv " gear.toml other.toml response.csv notes.txt models
# A value list from the help ("modes | response | ...").
contains "plot " modes response compare sweep work-precision frc stability '!gear.toml'
expect "plot work" work-precision
expect "plot --kind = st" stiffness stability
contains "plot modes " gear.toml response.csv

if ((failures > 0)); then
  echo "completion_test: $failures of $checks checks failed ($completion)"
  exit 1
fi
echo "completion_test: $checks checks passed ($completion)"

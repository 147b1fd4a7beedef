#!/usr/bin/env python3
"""The manual's generated reference covers the CLI (ctest docs.reference_generated).

Runs scripts/gen-reference.py on the built CLI into --work and checks, against the CLI itself,
that every command of `geardyn --list-commands` has a page holding its `--help` verbatim and a row
for each option of its `--list-options`, that the command index links every page, and that the
exit-status page lists every status of `geardyn --help` (this replaces the hand-kept tables the
README had). Needs no Sphinx.

Usage: docs_reference_test.py --source SRC --geardyn GEARDYN --work WORK
"""
import argparse
import os
import re
import shutil
import subprocess
import sys


def run(*args):
    return subprocess.run(args, check=True, capture_output=True, text=True).stdout


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--source", required=True)
    ap.add_argument("--geardyn", required=True)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    shutil.rmtree(a.work, ignore_errors=True)
    run(sys.executable, os.path.join(a.source, "scripts", "gen-reference.py"), a.geardyn, a.work)
    failures = []

    def check(ok, what):
        if not ok:
            failures.append(what)
            print(f"FAIL  {what}")

    commands = [line.split("\t")[0] for line in run(a.geardyn, "--list-commands").splitlines() if line]
    check(commands, "geardyn --list-commands printed no command")
    index = open(os.path.join(a.work, "commands", "index.md"), encoding="utf-8").read()
    for cmd in commands:
        path = os.path.join(a.work, "commands", f"{cmd}.md")
        if not os.path.isfile(path):
            check(False, f"no page for command {cmd}")
            continue
        page = open(path, encoding="utf-8").read()
        check(run(a.geardyn, cmd, "--help").rstrip() in page, f"{cmd}.md lacks `geardyn {cmd} --help` verbatim")
        check(f"]({cmd}.md)" in index and f"\n{cmd}\n" in index, f"the command index does not link {cmd}.md")
        for line in run(a.geardyn, cmd, "--list-options").splitlines():
            kind, name = line.split("\t")[:2]
            row = f"| `{name}` |" if kind == "option" else f"| {name.upper()} (positional) |"
            check(row in page, f"{cmd}.md has no row for {kind} {name}")
    main_help = run(a.geardyn, "--help")
    statuses = re.findall(r"(?<![\d.])(\d) (?=[a-z])", main_help[main_help.index("exit status:"):])
    check(len(statuses) >= 3, f"cannot read the exit statuses of geardyn --help: {statuses}")
    exit_page = open(os.path.join(a.work, "exit-status.md"), encoding="utf-8").read()
    for s in statuses:
        check(f"| {s} |" in exit_page, f"exit-status.md lacks status {s}")
    print(f"{len(commands)} commands, statuses {' '.join(statuses)}: {len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

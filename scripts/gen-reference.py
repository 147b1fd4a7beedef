#!/usr/bin/env python3
"""Writes the generated pages of the manual's reference from the built CLI's own help.

    gen-reference.py GEARDYN OUT_DIR

OUT_DIR/commands/index.md lists the commands of `geardyn --list-commands` (the command table in
cli/main.cpp); OUT_DIR/commands/CMD.md holds `geardyn CMD --help` as printed and a table of
`geardyn CMD --list-options` (name, kind, meaning); OUT_DIR/exit-status.md the exit statuses of
`geardyn --help`. Nothing here is written by hand, so the pages cannot drift from the CLI (the man
pages come from the same outputs, cmake/gen_manpages.sh). Run by scripts/build-docs.sh.
"""
import os
import re
import subprocess
import sys


def run(geardyn, *args):
    return subprocess.run([geardyn, *args], check=True, capture_output=True, text=True).stdout


def cell(text):
    return text.replace("|", "\\|").replace("`", "\\`").strip()


def fence(text):
    """A ```text block that no backtick run of TEXT can close."""
    ticks = "`" * max(3, 1 + max((len(m) for m in re.findall(r"`+", text)), default=0))
    return f"{ticks}text\n{text.rstrip()}\n{ticks}\n"


def write(path, text):
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)


def exit_statuses(main_help):
    """[(status, meaning)] from the `exit status:` paragraph of `geardyn --help`."""
    m = re.search(r"^exit status:(.*?)(?:\n\S|\Z)", main_help, re.S | re.M)
    if not m:
        sys.exit("gen-reference.py: 'geardyn --help' has no 'exit status:' paragraph")
    text = " ".join(m.group(1).split())
    pairs = re.findall(r"(\d+) (.*?)(?=, \d+ |$)", text)
    if not pairs:
        sys.exit(f"gen-reference.py: cannot read the exit statuses from: {text}")
    return pairs


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    geardyn, out = sys.argv[1], sys.argv[2]
    os.makedirs(os.path.join(out, "commands"), exist_ok=True)
    main_help = run(geardyn, "--help")
    version = run(geardyn, "--version").strip()
    commands = [line.split("\t", 1) for line in run(geardyn, "--list-commands").splitlines() if line]
    if not commands:
        sys.exit(f"gen-reference.py: '{geardyn} --list-commands' printed no command")

    rows = "\n".join(f"| {s} | {cell(m)} |" for s, m in exit_statuses(main_help))
    write(os.path.join(out, "exit-status.md"),
          "# Exit statuses\n\nAs `geardyn --help` states them:\n\n| status | meaning |\n|---|---|\n"
          f"{rows}\n")

    index = ["# Commands", "",
             f"Generated from `geardyn --list-commands`, `geardyn COMMAND --help` and "
             f"`geardyn COMMAND --list-options` of {version}.", "",
             fence(main_help), "| command | what it does |", "|---|---|"]
    index += [f"| [{name}]({name}.md) | {cell(summary)} |" for name, summary in commands]
    index += ["", "```{toctree}", ":hidden:", ""] + [name for name, _ in commands] + ["```", ""]
    write(os.path.join(out, "commands", "index.md"), "\n".join(index))

    for name, summary in commands:
        page = [f"# geardyn {name}", "", cell(summary[:1].upper() + summary[1:]) + ".", "",
                f"`geardyn {name} --help`:", "", fence(run(geardyn, name, "--help")),
                "Options (`--list-options`):", "",
                "| option | takes | meaning |", "|---|---|---|"]
        for line in run(geardyn, name, "--list-options").splitlines():
            kind, opt, takes, meaning = (line.split("\t") + ["", "", ""])[:4]
            if kind == "option":
                page.append(f"| `{opt}` | {'a value' if takes == 'value' else 'no value'} | {cell(meaning)} |")
            elif kind == "positional":
                count = "one" if takes == "1" else "any number"
                page.append(f"| {cell(opt.upper())} (positional) | {count} | {cell(meaning)} |")
        page += ["", "Exit statuses: [](../exit-status.md).", ""]
        write(os.path.join(out, "commands", f"{name}.md"), "\n".join(page))


if __name__ == "__main__":
    main()

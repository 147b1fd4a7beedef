#!/usr/bin/env python3
"""Runs the documented commands as written (ctest docs.readme_commands).

Every ```sh block of the documents in DOCS and of the manual's pages (docs/**/*.md) is split into commands (a line, its `\\` continuations
and heredocs); every ```python block is one command (run with `python3`). The commands of a
document run in order, as a reader would run them in one shell at the top of the source tree, in
a scratch folder of their own under --work, which links build (to --build), data, examples,
scripts and benchmarks (to the source tree), with HOME set to a folder in it, so that
`$HOME/.local` and every output stay there (a command that writes into data/ or examples/ would
write into the source tree: such a command belongs in SKIP). Each command runs in bash as

    set -eo pipefail; . build/env.sh; COMMAND

which is what the README asks of a reader (`. build/env.sh`, written by scripts/setup.sh through
scripts/write-env.sh; the ctest fixture docs.write_env writes it for this build). Without
build/env.sh the commands run with the caller's PATH. A command passes when it exits 0.

Commands that cannot run here are listed in SKIP (whole blocks in SKIP_BLOCKS) with the reason;
a command that takes more than LONG_S seconds is reported (not failed: its time depends on the
machine's load) as a candidate for it. EXPECTED_FAIL
lists commands that fail until another change lands; one that passes is reported, so that the
list cannot outlive its reason. An entry of any list that matches no documented command fails the
test too (the document changed: update the list).

Usage: readme_commands_test.py --source SRC --build BUILD --work WORK
"""
import argparse
import glob
import os
import re
import shutil
import subprocess
import sys
import time

# The documents with runnable blocks, relative to the source tree: these, and every page of the
# manual (docs/**/*.md, in path order; see docs_pages). BENCHMARKS.md has none: its commands are
# inline, in the prose.
DOCS = ["README.md", "data/golden/README.md"]

# The set-up is the build under test: "bash scripts/setup.sh && REST" runs REST only.
SETUP_PREFIX = "bash scripts/setup.sh && "

# Commands not run, with the reason (the command's text as documented, continuation lines joined
# with their backslash-newline).
SKIP = {
    "bash scripts/setup.sh && ctest --test-dir build --output-on-failure -j2":
        "the test suite itself (this test is part of it)",
    "cmake --build build --target golden":
        "rewrites data/golden/*.csv in the source tree",
    "cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build -j2":
        "the set-up: the build under test",
}

# Blocks not run, by their first command, with the reason.
SKIP_BLOCKS = {
    "mkdir -p shards                                        # Slurm opens the task logs there first":
        "needs a Slurm cluster (scripts/ci-slurm.sh runs a job array in CI)",
    "PARAMS='mesh.main.damping_ratio=0.03:0.17:200' SOLVERS=exact,modal,cvode JOURNAL=1 \\\n"
    "  sbatch --array=0-31 --cpus-per-task=4 scripts/slurm_sweep.sh --set 'shaft.*.damping_ratio=0.006'":
        "needs a Slurm cluster",
    "sudo scripts/slurm-local.sh start          # waits until the node is idle":
        "starts Slurm daemons as root (scripts/ci-slurm.sh does, in CI)",
    "sudo apt-get install help2man dpkg-dev file man-db   # man pages; the package's Depends; man":
        "installs system packages as root (scripts/ci-package.sh builds and checks the package in CI)",
}

# Commands expected to fail until another change lands.
EXPECTED_FAIL = {
}

LONG_S = 20       # a command slower than this is reported (the example build: 10 s alone, 27 s in ctest -j2)
TIMEOUT_S = 300   # a command slower than this fails

LINKS = ["data", "examples", "scripts", "benchmarks"]


def blocks(path):
    """(line number, language, text) of each ```sh and ```python block of a Markdown file."""
    out, lang, start, body = [], None, 0, []
    with open(path, encoding="utf-8") as f:
        for n, line in enumerate(f, 1):
            fence = re.match(r"^```(\w*)\s*$", line)
            if lang is None and fence and fence.group(1):
                lang, start, body = fence.group(1), n, []
            elif lang is not None and line.startswith("```"):
                if lang in ("sh", "python"):
                    out.append((start, lang, "".join(body)))
                lang = None
            elif lang is not None:
                body.append(line)
    return out


def commands(text):
    """The commands of a shell block: each line with its continuation lines and heredocs."""
    out, lines, i = [], text.splitlines(), 0
    while i < len(lines):
        cmd = lines[i]
        i += 1
        if not cmd.strip() or cmd.lstrip().startswith("#"):
            continue
        while cmd.endswith("\\") and i < len(lines):
            cmd += "\n" + lines[i]
            i += 1
        heredoc = re.search(r"<<-?\s*'?\"?(\w+)", cmd)
        if heredoc:
            while i < len(lines):
                cmd += "\n" + lines[i]
                i += 1
                if lines[i - 1].strip() == heredoc.group(1):
                    break
        out.append(cmd)
    return out


def docs_pages(source):
    """The manual's Markdown pages, docs/**/*.md relative to the source tree, sorted."""
    return sorted(os.path.relpath(p, source)
                  for p in glob.glob(os.path.join(source, "docs", "**", "*.md"), recursive=True))


def scratch(work, name, source, build):
    d = os.path.join(work, name)
    os.makedirs(os.path.join(d, "home"))
    os.symlink(build, os.path.join(d, "build"))
    for link in LINKS:
        os.symlink(os.path.join(source, link), os.path.join(d, link))
    return d


def run(cmd, cwd):
    env = {k: v for k, v in os.environ.items() if not k.startswith(("GEARDYN", "PYTHON"))}
    env["HOME"] = os.path.join(cwd, "home")
    script = "set -eo pipefail\n[ ! -f build/env.sh ] || . build/env.sh\n" + cmd + "\n"
    t0 = time.monotonic()
    try:
        p = subprocess.run(["bash", "-c", script], cwd=cwd, env=env, capture_output=True, text=True,
                           timeout=TIMEOUT_S)
        rc, err = p.returncode, "\n        ".join(p.stderr.strip().splitlines()[-10:])
    except subprocess.TimeoutExpired:
        rc, err = "timeout", f"more than {TIMEOUT_S} s"
    return rc, err, time.monotonic() - t0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--source", required=True)
    ap.add_argument("--build", required=True)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    source, build, a.work = os.path.realpath(a.source), os.path.realpath(a.build), os.path.abspath(a.work)
    if not os.path.isfile(os.path.join(build, "env.sh")):
        print(f"note: no {build}/env.sh (bash scripts/write-env.sh writes it): the commands run with this PATH")
    shutil.rmtree(a.work, ignore_errors=True)
    used, failures, ran = set(), [], 0
    for doc in DOCS + docs_pages(source):
        cwd = None
        for line, lang, text in blocks(os.path.join(source, doc)):
            cmds = commands(text) if lang == "sh" else [text]
            where = f"{doc}:{line}"
            first = cmds[0] if cmds else ""
            if first in SKIP_BLOCKS:
                used.add(first)
                print(f"skip  {where} (block of {len(cmds)}): {SKIP_BLOCKS[first]}")
                continue
            for cmd in cmds:
                shown = cmd.splitlines()[0] + (" ..." if "\n" in cmd else "")
                if cmd in SKIP:
                    used.add(cmd)
                    print(f"skip  {where} {shown}: {SKIP[cmd]}")
                    continue
                cwd = cwd or scratch(a.work, doc.replace("/", "_"), source, build)
                run_cmd = cmd[len(SETUP_PREFIX):] if cmd.startswith(SETUP_PREFIX) else cmd
                if lang == "python":
                    with open(os.path.join(cwd, "block.py"), "w") as f:
                        f.write(text)
                    run_cmd, shown = "python3 block.py", f"python block ({len(text.splitlines())} lines)"
                rc, err, seconds = run(run_cmd, cwd)
                ran += 1
                expected = EXPECTED_FAIL.get(cmd)
                if expected:
                    used.add(cmd)
                ok = (rc == 0) != bool(expected)
                status = "ok   " if ok else "FAIL "
                note = f" (expected to fail: {expected})" if expected else ""
                if rc != 0:
                    note += f" exit {rc}: {err}"
                elif expected:
                    note += " but it passes now: remove it from EXPECTED_FAIL"
                if seconds > LONG_S:  # reported, never a failure: the time depends on the machine's load
                    note += f" [took {seconds:.0f} s > {LONG_S} s: a candidate for SKIP]"
                print(f"{status}{seconds:6.1f} s  {where} {shown}{note}", flush=True)
                if not ok:
                    failures.append(f"{where} {shown}")
    stale = (set(SKIP) | set(SKIP_BLOCKS) | set(EXPECTED_FAIL)) - used
    for s in sorted(stale):
        failures.append(f"list entry matches no documented command: {s.splitlines()[0]}")
        print(f"FAIL  list entry matches no documented command: {s.splitlines()[0]}")
    print(f"{ran} commands run, {len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

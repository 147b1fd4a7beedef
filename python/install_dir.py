"""Prints where to install the geardyn package under PREFIX, relative to PREFIX: the folder this
interpreter searches for packages of that prefix. Run at install time by the interpreter the
module is built for (python/CMakeLists.txt), since `cmake --install --prefix` gives the prefix then.

The interpreter's own site folders (site.getsitepackages(): on Debian /usr/local/lib/python3.X/
dist-packages for /usr/local and /usr/lib/python3/dist-packages for /usr; a venv's site-packages)
and, unless user site folders are disabled, the user's (site.getusersitepackages(): the user base,
~/.local or $PYTHONUSERBASE, lib/python3.X/site-packages), whether they exist yet or not: the
first that lies in PREFIX/lib*. A prefix the interpreter does not search gets the standard
posix_prefix layout (lib/python3.X/site-packages), and a note on stderr: add it to PYTHONPATH.

Usage: python3 install_dir.py PREFIX
"""
import os
import site
import sys
import sysconfig


def main():
    prefix = os.path.realpath(sys.argv[1])
    searched = site.getsitepackages() + ([site.getusersitepackages()] if site.ENABLE_USER_SITE else [])
    for d in searched:
        rel = os.path.relpath(os.path.realpath(d), prefix)
        if rel.split(os.sep)[0].startswith("lib"):
            print(rel)
            return
    path = sysconfig.get_path("purelib", "posix_prefix", {"base": prefix, "platbase": prefix})
    print(f"geardyn: {sys.executable} does not search {prefix} for packages: installing the Python "
          f"module to {path} (add it to PYTHONPATH)", file=sys.stderr)
    print(os.path.relpath(path, prefix))


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""The README's code examples as the test suite runs them, so that they cannot rot.

  snippets.py cpp README.md OUT.cpp   writes the C++ example (section "Using it from C++") as a
                                      program: its #include lines first, the rest inside main()
  snippets.py python README.md        runs the Python example (section "Using it from Python")

The examples are taken verbatim from the first fenced block of their section.
"""
import pathlib
import sys


def block(readme, heading, lang):
    """The first ```lang block after the line `heading`; SystemExit naming what is missing."""
    lines = pathlib.Path(readme).read_text().splitlines()
    try:
        start = lines.index(heading)
    except ValueError:
        sys.exit(f"{readme}: no line {heading!r}")
    fence = "```" + lang
    for k in range(start + 1, len(lines)):
        if lines[k].startswith("## "):
            break
        if lines[k].strip() == fence:
            end = lines.index("```", k + 1)
            return lines[k + 1:end]
    sys.exit(f"{readme}: no {fence} block under {heading!r}")


def main():
    kind, readme = sys.argv[1], sys.argv[2]
    if kind == "cpp":
        code = block(readme, "## Using it from C++", "cpp")
        includes = [l for l in code if l.startswith("#include")]
        body = [l for l in code if not l.startswith("#include")]
        out = ["// Generated from README.md by tests/readme/snippets.py; do not edit.",
               *includes, "", "int main() {", *("  " + l for l in body), "  return 0;", "}", ""]
        pathlib.Path(sys.argv[3]).write_text("\n".join(out))
    elif kind == "python":
        code = "\n".join(block(readme, "## Using it from Python", "python"))
        exec(compile(code, f"{readme} (Python example)", "exec"), {"__name__": "__main__"})
        print("README Python example ran")
    else:
        sys.exit(f"unknown kind {kind!r}: expected cpp or python")


if __name__ == "__main__":
    main()

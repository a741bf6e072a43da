"""Every shell block of the documentation parses: each ```sh (or ```bash) block of README.md,
docs/*.md and examples/*/README.md goes through `bash -n`, so that a command a page tells a user to
type is at least a well-formed one. A page that shows a session with output uses a plain ``` block.

  python3 check_shell_blocks.py SOURCE_DIR
"""

import pathlib
import re
import subprocess
import sys

FENCE = re.compile(r"^```(\S*)[ \t]*$")
SHELL = {"sh", "bash", "shell"}


def blocks(page: pathlib.Path):
    """(first line number, info string, text) of every fenced block of `page`."""
    lines = page.read_text().splitlines()
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if m and m.group(1) != "":
            info, start = m.group(1), i + 1
            j = start
            while j < len(lines) and lines[j].rstrip() != "```":
                j += 1
            if j == len(lines):
                raise SystemExit(f"{page}:{i + 1}: a ```{info} block that is never closed")
            yield start + 1, info, "\n".join(lines[start:j]) + "\n"
            i = j + 1
        else:
            i += 1


def main(source: pathlib.Path) -> int:
    pages = [source / "README.md", *sorted((source / "docs").glob("*.md")),
             *sorted((source / "examples").glob("*/README.md"))]
    failures, checked = [], 0
    for page in pages:
        for line, info, text in blocks(page):
            if info.lower() in {"console", "shell-session"}:
                failures.append(f"{page.relative_to(source)}:{line}: a ```{info} block; use ```sh for commands "
                                "(checked by bash -n) or a plain ``` block for a session with output")
                continue
            if info not in SHELL:
                continue
            checked += 1
            r = subprocess.run(["bash", "-n"], input=text, text=True, capture_output=True)
            if r.returncode != 0:
                failures.append(f"{page.relative_to(source)}:{line}: bash -n: {r.stderr.strip()}")
            if re.search(r"^\s*\$ ", text, re.M):
                failures.append(f"{page.relative_to(source)}:{line}: a shell block with a `$ ` prompt; a "
                                "session with output goes in a plain ``` block")
    for f in failures:
        print(f, file=sys.stderr)
    print(f"check_shell_blocks: {checked} shell blocks in {len(pages)} pages, {len(failures)} problems")
    return 1 if failures or checked == 0 else 0


if __name__ == "__main__":
    sys.exit(main(pathlib.Path(sys.argv[1])))

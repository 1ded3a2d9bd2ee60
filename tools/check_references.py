#!/usr/bin/env python3
"""Checks that every reference in the tree points at something in the tree.

    tools/check_references.py [--root DIR] [--self-test]

What it checks, in every file git knows of (tracked, or untracked and not
ignored), outside fenced code blocks in Markdown:

  links      a Markdown link to a relative path: the file exists; with an
             #anchor, the target has a heading of that anchor (GitHub's
             rule: lower case, punctuation dropped, spaces to hyphens)
  paths      a path in a document, or in a comment of code, that names a file
             in the tree (it begins with one of the tree's top-level folders;
             in code, a .md path anywhere on the line): the file exists,
             relative to the file that names it or to the root; and nothing
             names a document outside the tree (a relative path that climbs
             above the root, or an absolute path to a document)
  sections   "FILE.md §N" (the path in backticks or a link, or bare): FILE
             has a heading numbered N ("## 6. ...", "### 6.2 ..."); and no
             section citation of an unnamed design document: the design
             lives in docs/architecture.md
  headers    a header named in a README (`chassis/rt/clock.hpp`, `bus.hpp`):
             it exists in the README's folder, or in the tree under that path

Each problem is printed as FILE:LINE: what; the exit status is 1 when there
is one, 0 otherwise (2 for a usage error). --self-test plants one broken
reference of each kind in a scratch tree and fails unless each is found.
It is written by hand: no packaged link checker reads paths out of C++
comments or knows this tree's section numbering.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

TEXT_SUFFIXES = {
    ".md", ".cpp", ".hpp", ".h", ".c", ".py", ".sh", ".txt", ".cmake", ".yaml", ".yml", ".idl", ".js", ".mjs",
    ".json", ".fll", ".fis", ".xml",
}
TEXT_NAMES = {"CMakeLists.txt", "run", ".gitignore"}
# What a path named in text may end with to be checked.
PATH_SUFFIXES = ("md", "yaml", "yml", "hpp", "cpp", "h", "py", "sh", "idl", "json", "fll", "fis", "txt", "cmake", "js",
                 "xml", "mcap")

COMMENT = {".cpp": "//", ".hpp": "//", ".h": "//", ".c": "//", ".js": "//", ".mjs": "//", ".py": "#", ".sh": "#",
           ".cmake": "#", ".txt": "#", ".yaml": "#", ".yml": "#", ".idl": "//", ".fll": "#"}
# Candidates for "outside the tree": relative paths that climb (kept only if
# they climb above the root, see outside()) and absolute paths to documents.
CLIMBING = re.compile(r"(?<![\w.-])((?:\.\./)+[\w.-]+(?:/[\w.-]+)*)")
ABSOLUTE_DOC = re.compile(r"(?<![\w.:/-])(/(?:[\w.-]+/)+[\w.-]+\.(?:md|pdf|tex|docx?))(?![\w/])")
LINK = re.compile(r"\]\(([^)\s]+)\)")
PATH = re.compile(r"(?<![\w/.$<>{}*-])((?:\.\./|\./)*(?:[\w.-]+/)+[\w.-]+\.(?:%s))(?![\w/])" % "|".join(PATH_SUFFIXES))
SECTION = re.compile(r"((?:\.\./|\./)*(?:[\w.-]+/)*[\w.-]+\.md)[`)\]]*,?\s*§\s?(\d+(?:\.\d+)*)")
DESIGN = re.compile(r"\bdesign\s*§\s?\d", re.IGNORECASE)
HEADER = re.compile(r"`((?:[\w.-]+/)*[\w.-]+\.(?:hpp|h))`")
HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")
NUMBERED = re.compile(r"^(\d+(?:\.\d+)*)[.\s]")


def outside(rel, text):
    """The paths in text that leave the tree: climbing above the root from the
    folder of the file rel (a path relative to the root), or absolute."""
    depth = len(Path(rel).parent.parts)
    found = [m.group(1) for m in CLIMBING.finditer(text)
             if len(re.match(r"(?:\.\./)+", m.group(1)).group(0)) // 3 > depth]
    return found + [m.group(1) for m in ABSOLUTE_DOC.finditer(text)]


def tree_files(root: Path) -> list[str]:
    try:
        out = subprocess.run(["git", "-C", str(root), "ls-files", "--cached", "--others", "--exclude-standard"],
                             check=True, capture_output=True, text=True).stdout
        files = [f for f in out.splitlines() if f and (root / f).is_file()]
    except (OSError, subprocess.CalledProcessError):
        files = []
        for d, subdirs, names in os.walk(root):
            subdirs[:] = [s for s in subdirs if s not in {".git", "build", "node_modules"}]
            files += [os.path.relpath(os.path.join(d, n), root) for n in names]
    return sorted(f for f in files if "node_modules/" not in f)


def is_text(path: str) -> bool:
    p = Path(path)
    return p.suffix in TEXT_SUFFIXES or p.name in TEXT_NAMES


def slug(heading: str) -> str:
    text = re.sub(r"`|\*\*|\*|_(?=\w)|\[([^\]]*)\]\([^)]*\)", lambda m: m.group(1) or "", heading).strip().lower()
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


class Tree:
    def __init__(self, root: Path):
        self.root = root
        self.files = tree_files(root)
        self.file_set = set(self.files)
        self.dirs = {str(Path(f).parent) for f in self.files}
        for f in self.files:
            for p in Path(f).parents:
                self.dirs.add(str(p))
        self.top = {Path(f).parts[0] for f in self.files if len(Path(f).parts) > 1}
        self._headings: dict[str, list[str]] = {}

    def headings(self, rel: str) -> list[str]:
        if rel not in self._headings:
            out, fenced = [], False
            for line in (self.root / rel).read_text(errors="replace").splitlines():
                if line.lstrip().startswith("```"):
                    fenced = not fenced
                    continue
                m = HEADING.match(line)
                if m and not fenced:
                    out.append(m.group(2))
            self._headings[rel] = out
        return self._headings[rel]

    def resolve(self, base: str, target: str) -> str | None:
        """The tree-relative path `target` names from file `base`, if it is in the tree."""
        for start in (str(Path(base).parent), ""):
            cand = os.path.normpath(os.path.join(start, target))
            if cand.startswith(".."):
                continue
            if cand in self.file_set or cand in self.dirs:
                return cand
        return None


def lines_outside_fences(text: str, markdown: bool):
    fenced = False
    for n, line in enumerate(text.splitlines(), 1):
        if markdown and line.lstrip().startswith("```"):
            fenced = not fenced
            continue
        if not fenced:
            yield n, line


def check_file(tree: Tree, rel: str, problems: list[str]) -> None:
    try:
        text = (tree.root / rel).read_text()
    except (UnicodeDecodeError, OSError):
        return
    md = rel.endswith(".md")
    readme = Path(rel).name == "README.md"

    def bad(n: int, what: str) -> None:
        problems.append(f"{rel}:{n}: {what}")

    for n, line in lines_outside_fences(text, md):
        if md:
            for target in LINK.findall(line):
                if re.match(r"^[a-z][a-z0-9+.-]*:", target) or target.startswith("/"):
                    continue  # a URL, mailto:, an absolute path
                path, _, anchor = target.partition("#")
                dest = rel if not path else tree.resolve(rel, path)
                if dest is None:
                    bad(n, f"link to '{path}', which is not in the tree")
                elif anchor and dest.endswith(".md") and anchor not in {slug(h) for h in tree.headings(dest)}:
                    bad(n, f"link to '{target}': {dest} has no heading '#{anchor}'")
        if md:
            prose = LINK.sub("]()", line)
        else:
            marker = COMMENT.get(Path(rel).suffix, "#" if Path(rel).name == "CMakeLists.txt" else None)
            at = line.find(marker) if marker else -1
            prose = line[at:] if at >= 0 else ""
        for path in outside(rel, line):
            bad(n, f"names '{path}', outside the tree: the project cites only what is in it")
        for path in PATH.findall(prose if md else line):
            # Paths relative to something else than this file (a configuration
            # value's "../vehicles/x.yaml") are not references; .md ones are.
            in_prose = path in prose
            first = Path(path).parts[0]
            checked = path.endswith(".md") or (in_prose and first in tree.top and not path.startswith(("./", "../")))
            if checked and not outside(rel, path) and tree.resolve(rel, path) is None:
                bad(n, f"names '{path}', which is not in the tree")
        if DESIGN.search(line):
            bad(n, "cites a design document by section; the design is docs/architecture.md")
        for path, number in SECTION.findall(line):
            dest = tree.resolve(rel, path)
            if dest is None:
                continue  # reported as a path already
            numbers = {m.group(1) for h in tree.headings(dest) if (m := NUMBERED.match(h))}
            if number not in numbers:
                bad(n, f"'{path} §{number}': {dest} has no section {number}")
        if readme:
            for header in HEADER.findall(line):
                if "/" in header and not header.startswith("chassis/"):
                    continue  # a system header (linux/..., sys/...)
                here = str(Path(rel).parent)
                found = tree.resolve(rel, header) is not None or any(
                    f.endswith("/" + header) and (f.startswith(here + "/") or "/" in header) for f in tree.files)
                if not found:
                    bad(n, f"names header '{header}', which is not in the tree")


def check(root: Path) -> list[str]:
    tree = Tree(root)
    problems: list[str] = []
    me = os.path.relpath(Path(__file__).resolve(), root.resolve())
    for rel in tree.files:
        if is_text(rel) and rel != me:
            check_file(tree, rel, problems)
    return problems


def planted(name: str, section: int = 0) -> str:
    """A reference to docs/NAME (and its section) for the self-test's planted tree."""
    return "docs" + "/" + name + (f" \u00a7{section}" if section else "")


def self_test() -> int:
    """One good and one broken reference of each kind: each broken one must be found, no good one."""
    files = {
        "docs/a.md": "# A\n\n## 1. One\n\n## Two words: here\n",
        "libs/x/include/chassis/x/good.hpp": "#pragma once\n",
        "libs/x/README.md": "`chassis/x/good.hpp` `good.hpp` `chassis/x/gone.hpp`\n"
                            "[ok](../../docs/a.md#two-words-here) [bad](../../docs/a.md#three)\n"
                            "```\n[not a link](nowhere.md)\n```\n",
        # The planted citations are put together here, so that no line of the
        # tree itself reads as a citation of a document it does not hold.
        "libs/x/src/x.cpp": "// see " + " and ".join([planted("a.md", 1), planted("a.md", 2), planted("missing.md")])
                            + ", " + "design" + " \u00a7" + "4\n"
                            "const char* f = \"libs/none.yaml\";  // a value, not a reference\n"
                            "// ../../../../notes/x.md and ../include/chassis/x/good.hpp\n",
        "README.md": "[gone](docs/gone.md) `docs/a.md` §1\n",
    }
    expected = {
        "libs/x/README.md:1: names header 'chassis/x/gone.hpp'",
        "libs/x/README.md:2: link to '../../docs/a.md#three'",
        f"libs/x/src/x.cpp:1: '{planted('a.md', 2)}'",
        f"libs/x/src/x.cpp:1: names '{planted('missing.md')}'",
        "libs/x/src/x.cpp:1: cites a design document",
        "libs/x/src/x.cpp:3: names '../../../../notes/x.md', outside the tree",
        "README.md:1: link to 'docs/gone.md'",
    }
    with tempfile.TemporaryDirectory() as d:
        for rel, body in files.items():
            (Path(d) / rel).parent.mkdir(parents=True, exist_ok=True)
            (Path(d) / rel).write_text(body)
        problems = check(Path(d))
    missed = [e for e in expected if not any(p.startswith(e) for p in problems)]
    extra = [p for p in problems if not any(p.startswith(e) for e in expected)]
    for m in missed:
        print(f"self-test: not found: {m}")
    for x in extra:
        print(f"self-test: reported but fine: {x}")
    if missed or extra:
        return 1
    print(f"self-test: {len(expected)} planted references found, nothing else")
    return 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--root", type=Path, default=Path(__file__).resolve().parent.parent, help="the tree (default: this checkout)")
    ap.add_argument("--self-test", action="store_true", help="find planted broken references in a scratch tree")
    a = ap.parse_args()
    if a.self_test:
        return self_test()
    problems = check(a.root)
    for p in problems:
        print(p)
    print(f"{len(problems)} dangling reference(s)" if problems else "every reference points into the tree")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())

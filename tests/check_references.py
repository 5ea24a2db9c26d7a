#!/usr/bin/python3
"""Every reference in the repository points inside it.

Scans the tracked text files (git ls-files, else every file outside build/)
and fails, naming file and line, on:
  - a document beside the repository (a path that climbs out of it with ../);
  - a citation of docs/method.md or docs/hardware.md ("method.md §3.7") whose
    document or section heading does not exist, or the old "method.md
    section N" form;
  - a relative Markdown link, or a back-quoted repository path in a
    Markdown file, that names no file or folder of the repository;
  - an absolute path of a development machine (/work/..., /root/..., /home/...);
  - an issue number (the tracker is not part of the repository).

Usage: check_references.py [ROOT]      (default: the repository of this file)
       check_references.py --self-test (feeds it bad references; must fail each)
"""
import glob
import os
import re
import subprocess
import sys
import tempfile

DOCS = ("method", "hardware")
SELF = "tests/check_references.py"
TOP = ("docs", "host", "libfringe", "platform", "python", "tests")

OUTSIDE = re.compile(r"\.\./shared\b|\bshared/(?:anchors|method\.md|design\.md|seed)")
CITE = re.compile(r"(?<![\w-])([\w./-]*?)\b(" + "|".join(DOCS) + r")\.md\b")
OLD_FORM = re.compile(r"\b(?:" + "|".join(DOCS) + r")\.md,?\s+sections?\s+\d")
SECTION = re.compile(r"§\s*(\d+(?:\.\d+)*)")
MD_LINK = re.compile(r"\]\(([^)\s]+)\)")
BACKQUOTED = re.compile(r"`((?:" + "|".join(TOP) + r")/[^`\s]*)`")
DEV_PATH = re.compile(r"(?<![\w.~-])/(?:work|root|home)/[\w.+-]+")
ISSUE = re.compile(r"\bissues?\s*(?:#|no\.?\s*|number\s*)?\d+\b|\bissues/\d+\b", re.I)


def tracked(root):
    try:
        out = subprocess.run(["git", "-C", root, "ls-files", "-z"], check=True,
                             capture_output=True).stdout.decode()
        files = [f for f in out.split("\0") if f]
        if files:
            return files
    except (OSError, subprocess.CalledProcessError):
        pass
    files = []
    for d, dirs, names in os.walk(root):
        dirs[:] = [x for x in dirs if x not in (".git", "build", "out")]
        files += [os.path.relpath(os.path.join(d, n), root) for n in names]
    return files


def headings(path):
    """Section numbers of a document: "## 3. Title" -> 3, "### 3.7 Title" -> 3.7."""
    nums = set()
    with open(path, encoding="utf-8") as f:
        for line in f:
            m = re.match(r"#{2,4}\s+(\d+(?:\.\d+)*)\.?\s", line)
            if m:
                nums.add(m.group(1))
    return nums


def check(root):
    errors = []
    sections = {}
    for d in DOCS:
        p = os.path.join(root, "docs", d + ".md")
        sections[d] = headings(p) if os.path.isfile(p) else None
    for rel in tracked(root):
        if rel == SELF:  # holds the bad examples of its self-test
            continue
        path = os.path.join(root, rel)
        if not os.path.isfile(path):
            continue
        with open(path, "rb") as f:
            data = f.read()
        if b"\0" in data[:8192]:
            continue
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError:
            continue
        md = rel.endswith(".md")
        here = os.path.dirname(rel)
        for no, line in enumerate(text.splitlines(), 1):
            where = f"{rel}:{no}"
            if OUTSIDE.search(line):
                errors.append(f"{where}: refers to a document beside the repository: {line.strip()}")
                continue
            if OLD_FORM.search(line):
                errors.append(f"{where}: cite sections as docs/<doc>.md §N: {line.strip()}")
            cites = list(CITE.finditer(line))
            for i, m in enumerate(cites):
                prefix, doc = m.group(1), m.group(2)
                if prefix and not (prefix.endswith("docs/") or prefix == "docs/"):
                    if not os.path.normpath(os.path.join(here, prefix + doc + ".md")) == os.path.join("docs", doc + ".md"):
                        errors.append(f"{where}: {prefix}{doc}.md is not docs/{doc}.md")
                        continue
                if sections[doc] is None:
                    errors.append(f"{where}: cites {doc}.md, but docs/{doc}.md does not exist")
                    continue
                end = cites[i + 1].start() if i + 1 < len(cites) else len(line)
                for s in SECTION.findall(line[m.end():end]):
                    if s not in sections[doc]:
                        errors.append(f"{where}: docs/{doc}.md has no section §{s}")
            if DEV_PATH.search(line):
                errors.append(f"{where}: absolute path of a development machine: {line.strip()}")
            if ISSUE.search(line):
                errors.append(f"{where}: names an issue of the tracker: {line.strip()}")
            if md:
                targets = [t for t in MD_LINK.findall(line) if not re.match(r"[a-z]+:|#", t)]
                for t in targets:
                    t = t.split("#")[0]
                    if t and not os.path.exists(os.path.join(root, here, t)):
                        errors.append(f"{where}: link to {t}, which is not in the repository")
                for t in BACKQUOTED.findall(line):
                    if re.search(r"[<>*${}|]", t):
                        continue
                    t = t.rstrip(".,:;)")
                    if not any(glob.glob(glob.escape(os.path.join(r, t)) + x) for r in (root, os.path.join(root, here))
                               for x in ("", ".*")):
                        errors.append(f"{where}: `{t}` is not in the repository")
    return errors


def self_test():
    bad = {
        "a.md": "See ../" "shared/method.md.\n",  # split: the repository never names it whole
        "b.c": "/* method.md section 3 */\n",
        "c.c": "/* docs/method.md §42 */\n",
        "d.md": "[x](docs/nothere.md)\n",
        "e.cpp": "// See /home/me/notes.txt\n",
        "f.sh": "# checks (issue 7)\n",
        "g.md": "The file `platform/nothere.yaml`.\n",
        "h.c": "/* hardware.md §1.9 */\n",
    }
    good = "/* docs/method.md §3.7 and §1, docs/hardware.md §1.2; [m](docs/method.md) */\n"
    failed = 0
    for name, body in bad.items():
        with tempfile.TemporaryDirectory() as d:
            os.makedirs(os.path.join(d, "docs"))
            with open(os.path.join(d, "docs", "method.md"), "w") as f:
                f.write("## 1. One\n### 3.7 Order\n")
            with open(os.path.join(d, "docs", "hardware.md"), "w") as f:
                f.write("### 1.2 Packet\n")
            with open(os.path.join(d, "ok.md"), "w") as f:
                f.write(good)
            with open(os.path.join(d, name), "w") as f:
                f.write(body)
            errs = check(d)
            if len(errs) != 1:
                print(f"check_references self-test: {name!r} gave {errs}")
                failed = 1
    return failed


def main():
    if sys.argv[1:] == ["--self-test"]:
        return self_test()
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    errors = check(root)
    for e in errors:
        print("check-references:", e)
    if errors:
        print(f"check-references: {len(errors)} reference(s) point outside the repository")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

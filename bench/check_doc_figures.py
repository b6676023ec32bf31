#!/usr/bin/env python3
"""Every measured figure the README and docs/ quote from a results file must be in that file.

usage: check_doc_figures.py PROJECT_ROOT   (exit 1 listing each mismatch; `make bench` runs it last)

A paragraph (text between blank lines) of README.md or docs/*.md that names a file of
bench/results/ (a link or a path) quotes that file: each figure in it with a unit of measurement
(a number followed by %, × (not a size such as 640×480), x, s, ms, µs, ns, MB, MiB, GB, GiB, kB, bytes, B, Mrays/s, or
M triangles/s) must appear, as the same digits, in one of the results files the paragraph names.
A figure written as a range (0.84-0.86, 0.84–0.86) checks both ends. Figures of paragraphs that
name no results file are the text's own (sizes, limits, settings) and are not checked.
"""
import os
import re
import sys

UNIT = r"(?:%|×(?!\s?\d)|x\b|s\b|ms\b|µs\b|ns\b|MB\b|MiB\b|GB\b|GiB\b|kB\b|bytes\b|B\b|Mrays/s|M triangles/s)"
FIGURE = re.compile(r"(?<![\w.^/])(\d+(?:\.\d+)?)(?:\s?[-–]\s?(\d+(?:\.\d+)?))?\s?" + UNIT)
RESULT = re.compile(r"bench/results/([\w.-]+\.(?:md|csv))")


def digits_in(text, number):
    return re.search(r"(?<![\d.])" + re.escape(number) + r"(?![\d])", text) is not None


def check(root):
    docs = [os.path.join(root, "README.md")] + sorted(
        os.path.join(root, "docs", f) for f in os.listdir(os.path.join(root, "docs"))
        if f.endswith(".md"))
    problems, checked = [], 0
    for doc in docs:
        text = open(doc, encoding="utf-8").read()
        line = 1
        for paragraph in re.split(r"\n\s*\n", text):
            start = line
            line += paragraph.count("\n") + 2
            names = sorted(set(RESULT.findall(paragraph)))
            if not names:
                continue
            sources = []
            for name in names:
                path = os.path.join(root, "bench", "results", name)
                if not os.path.exists(path):
                    problems.append(f"{os.path.relpath(doc, root)}:{start}: bench/results/{name} does not exist")
                    continue
                sources.append(open(path, encoding="utf-8").read())
            if not sources:
                continue
            for m in FIGURE.finditer(RESULT.sub("", paragraph)):
                for number in filter(None, m.groups()):
                    checked += 1
                    if not any(digits_in(s, number) for s in sources):
                        problems.append(f"{os.path.relpath(doc, root)}:{start}: \"{m.group(0)}\" "
                                        f"is not in {', '.join('bench/results/' + n for n in names)}")
    return problems, checked


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    problems, checked = check(sys.argv[1])
    for p in problems:
        print("check_doc_figures: " + p)
    print(f"check_doc_figures: {checked} figures checked, {len(problems)} not in their results files")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""The README's performance table is bench/RESULTS.md's comparison table, with the commit and
date it was measured at. `--write` copies it in (scripts/bench.sh runs it after a measurement);
`--check` fails when the two disagree (scripts/test.sh runs it, so the README cannot drift)."""
import pathlib
import re
import sys

root = pathlib.Path(__file__).resolve().parent.parent
readme_path, results_path = root / "README.md", root / "bench" / "RESULTS.md"
BEGIN, END = "<!-- results:begin (scripts/readme_results.py) -->", "<!-- results:end -->"


def expected_block(results: str) -> str:
    commit = re.search(r"^- commit: (.+)$", results, re.M)
    date = re.search(r"^- date: (.+)$", results, re.M)
    section = results.split("## Comparisons", 1)[1].split("\n## ", 1)[0]  # the comparisons, not every benchmark
    table = [line for line in section.strip().splitlines() if line.startswith("|")]
    lines = [BEGIN,
             f"Measured at commit {commit.group(1) if commit else '?'} ({date.group(1) if date else '?'}):",
             ""] + table + [END]
    return "\n".join(lines)


def main() -> int:
    mode = sys.argv[1] if len(sys.argv) > 1 else "--check"
    readme, results = readme_path.read_text(), results_path.read_text()
    if BEGIN not in readme or END not in readme:
        print(f"readme_results: {readme_path} has no {BEGIN} … {END} block", file=sys.stderr)
        return 1
    start, stop = readme.index(BEGIN), readme.index(END) + len(END)
    want = expected_block(results)
    if mode == "--write":
        readme_path.write_text(readme[:start] + want + readme[stop:])
        return 0
    if readme[start:stop] != want:
        print("readme_results: README.md's performance table differs from bench/RESULTS.md; "
              "run scripts/readme_results.py --write", file=sys.stderr)
        return 1
    print("readme_results: README's performance table is bench/RESULTS.md's")
    return 0


if __name__ == "__main__":
    sys.exit(main())

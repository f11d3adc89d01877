#!/usr/bin/env python3
"""Refresh the case-key tables in docs/ from the readers' key tables (`crushlab keys <kind>`).

Every block between "<!-- BEGIN keys <kind> <section> -->" and "<!-- END keys -->" in the docs
pages is replaced by what the binary prints for that section; the test
CaseFiles.DocsListExactlyTheKeysTheReadersRead fails while a page is stale.
Usage: python3 scripts/update_key_docs.py [build/bin/crushlab]
"""
import re
import subprocess
import sys
from pathlib import Path

root = Path(__file__).resolve().parent.parent
binary = sys.argv[1] if len(sys.argv) > 1 else str(root / "build/bin/crushlab")
blocks = {}
for kind in ("scene", "generation", "crush", "oedometer", "calibration", "bridge", "fem", "study"):
    text = subprocess.run([binary, "keys", kind], check=True, capture_output=True, text=True).stdout
    for m in re.finditer(r"<!-- BEGIN keys (\S+) (\S+) -->\n.*?<!-- END keys -->\n", text, re.S):
        blocks[(m.group(1), m.group(2))] = m.group(0)
pattern = re.compile(r"<!-- BEGIN keys (\S+) (\S+) -->\n.*?<!-- END keys -->\n", re.S)
for page in sorted((root / "docs").glob("*.md")):
    old = page.read_text()
    new = pattern.sub(lambda m: blocks.get((m.group(1), m.group(2)), m.group(0)), old)
    if new != old:
        page.write_text(new)
        print("updated", page.relative_to(root))

"""Every row that links a derivation section links a heading that exists (GitHub's anchors:
lower case, punctuation dropped, spaces to hyphens), so a renamed section shows up here."""

from __future__ import annotations

import re
from pathlib import Path

from app.core.validation import read_report
from app.core.validation.stored import STORED_REPORT

ROOT = Path(__file__).resolve().parents[3]


def _anchors(path: Path) -> set[str]:
    out = set()
    for line in path.read_text(encoding="utf-8").splitlines():
        m = re.match(r"^#+\s+(.*)$", line)
        if m:
            text = re.sub(r"[^\w\- ]", "", m.group(1).strip().lower())
            out.add(text.replace(" ", "-"))
    return out


def test_doc_links_name_existing_sections():
    rows = read_report(STORED_REPORT).rows
    links = {r.doc for r in rows if r.doc}
    assert links
    for link in links:
        file, _, anchor = link.partition("#")
        assert (ROOT / file).is_file(), link
        assert anchor in _anchors(ROOT / file), link

"""The docs' links resolve: every relative link in the README, docs/ and the experiments log points
at a file of the repository (and, with #anchor, at one of its headings)."""

from __future__ import annotations

import re
from pathlib import Path

from conftest import REPO

DOCS = [
    REPO / "README.md",
    *sorted((REPO / "docs").glob("*.md")),
    REPO / "experiments" / "README.md",
    *sorted((REPO / "experiments" / "notes").glob("*.md")),
    *sorted((REPO / "experiments").glob("*/README.md")),
    *sorted((REPO / "experiments" / "results" / "archive").glob("*/README.md")),
]
LINK = re.compile(r"\]\(([^)\s]+)\)")


def headings(path: Path) -> set[str]:
    """GitHub's anchors of a markdown file's headings (repeats get -1, -2, ...)."""
    found: set[str] = set()
    seen: dict[str, int] = {}
    text = re.sub(r"```.*?```", "", path.read_text(), flags=re.S)
    for title in re.findall(r"^#{1,6}\s+(.*)$", text, flags=re.M):
        slug = re.sub(r"[^\w\- ]", "", title.strip().lower()).replace(" ", "-")
        count = seen.get(slug, 0)
        found.add(slug if count == 0 else f"{slug}-{count}")
        seen[slug] = count + 1
    return found


def broken_links(path: Path) -> list[str]:
    broken = []
    text = re.sub(r"```.*?```", "", path.read_text(), flags=re.S)
    for target in LINK.findall(text):
        if re.match(r"[a-z]+:", target):  # https:, mailto:
            continue
        file, _, anchor = target.partition("#")
        resolved = (path.parent / file).resolve() if file else path
        if not resolved.exists():
            broken.append(target)
        elif anchor and resolved.suffix == ".md" and anchor not in headings(resolved):
            broken.append(target)
    return broken


def test_every_relative_link_of_the_docs_resolves():
    assert len(DOCS) > 10
    broken = {str(p.relative_to(REPO)): links for p in DOCS if (links := broken_links(p))}
    assert not broken, broken


def test_a_broken_link_is_found(tmp_path):
    page = tmp_path / "page.md"
    (tmp_path / "there.md").write_text("# A heading\n")
    page.write_text("[ok](there.md#a-heading) [gone](missing.md) [bad anchor](there.md#nowhere)\n")
    assert broken_links(page) == ["missing.md", "there.md#nowhere"]

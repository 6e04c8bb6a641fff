"""Check the internal links of the built HTML documentation (offline: no linkcheck).

Usage: ``python docs/check_links.py docs/_build/html``. Every relative ``href`` and ``src``
of every page must name a file of the build, and every ``#fragment`` an ``id`` in the page
it points to. External links (``http:``, ``https:``, ``mailto:``) are not fetched. Prints
one line per broken link and exits 1 if there is any, 0 otherwise.
"""

from __future__ import annotations

import sys
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

EXTERNAL = ("http", "https", "mailto", "ftp", "data", "javascript")


class _Page(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.links: list[str] = []
        self.ids: set[str] = set()

    def handle_starttag(self, tag, attrs):
        for name, value in attrs:
            if value is None:
                continue
            if name == "id" or (name == "name" and tag == "a"):
                self.ids.add(value)
            elif (name == "href" and tag in ("a", "area", "link")) or name == "src":
                self.links.append(value)


def _parse(path: Path) -> _Page:
    page = _Page()
    page.feed(path.read_text(encoding="utf-8", errors="replace"))
    return page


def broken_links(root: Path) -> list[str]:
    """One line per internal link under ``root`` that does not resolve."""
    root = root.resolve()
    pages = {path: _parse(path) for path in sorted(root.rglob("*.html"))}
    problems = []
    for path, page in pages.items():
        for link in page.links:
            parts = urlsplit(link)
            if parts.scheme in EXTERNAL or parts.netloc:
                continue
            target = (path.parent / unquote(parts.path)).resolve() if parts.path else path
            if target.is_dir():
                target = target / "index.html"
            where = path.relative_to(root)
            if not target.exists():
                problems.append(f"{where}: {link}: no such file")
                continue
            if parts.fragment and target.suffix == ".html":
                ids = pages[target].ids if target in pages else _parse(target).ids
                if unquote(parts.fragment) not in ids:
                    problems.append(f"{where}: {link}: no anchor #{parts.fragment}")
    return problems


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1 or not Path(args[0]).is_dir():
        print("usage: python docs/check_links.py BUILD_DIR (e.g. docs/_build/html)",
              file=sys.stderr)
        return 2
    problems = broken_links(Path(args[0]))
    for line in problems:
        print(line)
    pages = sum(1 for _ in Path(args[0]).rglob("*.html"))
    print(f"{len(problems)} broken internal link(s) in {pages} pages", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())

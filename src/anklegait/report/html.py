"""A small, dependency-free HTML report: ``report/index.html`` plus PNG figures.

Each capability contributes :class:`Section` objects; figures are saved next to the page.
"""

from __future__ import annotations

import html
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

_CSS = """
body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}
h1{border-bottom:2px solid #345}h2{color:#345;margin-top:2em}
table{border-collapse:collapse;margin:1em 0;max-width:100%}
td,th{border:1px solid #bbb;padding:3px 8px;overflow-wrap:break-word}
th{background:#eef}td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
figure{display:inline-block;margin:0.5em}figure img{max-width:100%}
.warn{background:#fff4e0;border-left:4px solid #e90;padding:0.5em 1em}
.meta{color:#666;font-size:90%}
"""


def _cell(value: Any) -> str:
    if isinstance(value, float):
        return f'<td class="num">{value:.4g}</td>'
    if isinstance(value, int) and not isinstance(value, bool):
        return f'<td class="num">{value}</td>'
    return f"<td>{html.escape(str(value))}</td>"


def table_html(header: Sequence[str], rows: Sequence[Sequence[Any]], caption: str = "") -> str:
    """An HTML table; floats get four significant digits."""
    cap = f"<caption>{html.escape(caption)}</caption>" if caption else ""
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(_cell(v) for v in row) + "</tr>" for row in rows)
    return f"<table>{cap}<tr>{head}</tr>{body}</table>"


@dataclass
class Section:
    """One report section: a title, HTML blocks in order, and figure file names."""

    title: str
    blocks: list[str] = field(default_factory=list)

    def text(self, paragraph: str) -> Section:
        """Add an escaped paragraph."""
        self.blocks.append(f"<p>{html.escape(paragraph)}</p>")
        return self

    def warning(self, message: str) -> Section:
        """Add a highlighted warning (flagged results, skipped inputs)."""
        self.blocks.append(f'<p class="warn">{html.escape(message)}</p>')
        return self

    def table(
        self, header: Sequence[str], rows: Sequence[Sequence[Any]], caption: str = ""
    ) -> Section:
        """Add a table."""
        self.blocks.append(table_html(header, rows, caption))
        return self

    def figure(self, filename: str, caption: str = "") -> Section:
        """Add a figure saved as ``filename`` next to ``index.html``."""
        cap = f"<figcaption>{html.escape(caption)}</figcaption>" if caption else ""
        src, alt = html.escape(filename), html.escape(caption)
        self.blocks.append(f'<figure><img src="{src}" alt="{alt}">{cap}</figure>')
        return self

    def raw(self, block: str) -> Section:
        """Add trusted HTML."""
        self.blocks.append(block)
        return self


@dataclass
class Report:
    """A report folder; sections are rendered in the order they were added."""

    directory: Path
    title: str = "anklegait report"
    sections: list[Section] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.directory = Path(self.directory)
        self.directory.mkdir(parents=True, exist_ok=True)

    def path(self, filename: str) -> Path:
        """Where a figure called ``filename`` is to be saved."""
        return self.directory / filename

    def section(self, title: str) -> Section:
        """Start and return a new section."""
        sec = Section(title)
        self.sections.append(sec)
        return sec

    def write(self) -> Path:
        """Write ``index.html`` and return its path."""
        stamp = time.strftime("%Y-%m-%d %H:%M:%S")
        toc = "".join(
            f'<li><a href="#s{i}">{html.escape(s.title)}</a></li>'
            for i, s in enumerate(self.sections)
        )
        body = "".join(
            f'<h2 id="s{i}">{html.escape(s.title)}</h2>' + "\n".join(s.blocks)
            for i, s in enumerate(self.sections)
        )
        page = (
            f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(self.title)}"
            f"</title><style>{_CSS}</style></head><body><h1>{html.escape(self.title)}</h1>"
            f"<p class='meta'>Generated {stamp}</p><ul>{toc}</ul>{body}</body></html>"
        )
        index = self.directory / "index.html"
        index.write_text(page, encoding="utf-8")
        return index

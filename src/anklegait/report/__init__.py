"""The HTML report written by ``anklegait demo``: sections of text, tables and figures."""

from anklegait.report.html import Report, Section

__all__ = ["Report", "Section"]

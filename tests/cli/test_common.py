"""Helpers shared by the commands."""

from __future__ import annotations

from rich.console import Console

from anklegait.cli._common import cell_text, print_table


def test_print_table_prints_square_brackets_instead_of_reading_them_as_markup() -> None:
    console = Console(record=True, width=200)
    header = ["row", "phase RMSE [95 % CI]", "mean [min, max]"]
    print_table(header, [["[bold]x", 1.234567, None]], "over the splits [3]", console)
    text = console.export_text()
    for part in ("[95 % CI]", "[min, max]", "[bold]x", "1.235", "n/a", "over the splits [3]"):
        assert part in text
    assert cell_text(2.0) == "2" and cell_text("a") == "a"

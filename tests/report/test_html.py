from anklegait.report import Report


def test_report_renders_sections_tables_and_escapes(tmp_path):
    rep = Report(tmp_path / "r", title="T")
    sec = rep.section("Data <summary>")
    sec.text("a & b").table(["x", "y"], [(1, 0.123456), ("z", True)]).warning("careful")
    sec.figure("f.png", "caption")
    index = rep.write()
    page = index.read_text()
    assert "Data &lt;summary&gt;" in page and "a &amp; b" in page
    assert "0.1235" in page and 'src="f.png"' in page and "careful" in page
    assert rep.path("f.png") == tmp_path / "r" / "f.png"

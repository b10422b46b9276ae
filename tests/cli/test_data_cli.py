from typer.testing import CliRunner

from anklegait.cli import app, run
from anklegait.data.dataset import write_dataset

runner = CliRunner()


def test_info_and_plot(tmp_path, tiny_frame):
    ds = write_dataset(tiny_frame, tmp_path / "ds")
    res = runner.invoke(app, ["data", "info", str(ds)])
    assert res.exit_code == 0, res.output
    assert "subjects" in res.output and "walk / run" in res.output
    png = tmp_path / "p.png"
    res = runner.invoke(app, ["data", "plot", str(ds), "--out", str(png)])
    assert res.exit_code == 0, res.output
    assert png.exists()


def test_info_on_bad_folder_is_a_clear_error(tmp_path, capsys):
    assert run(["data", "info", str(tmp_path)]) == 2
    assert capsys.readouterr().err == f"error: {tmp_path}: no .parquet files\n"

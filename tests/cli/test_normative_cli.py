"""``--stage2 normative``: train writes the table, ``anklegait normative`` adds it to a
folder (the same bytes), stream/export/simulate/run refuse a folder without one."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
from typer.testing import CliRunner

from anklegait.cli import app
from anklegait.cli._common import STAGE2_CHOICES
from anklegait.data.dataset import read_datasets, write_dataset
from anklegait.models.checksums import verify
from anklegait.runtime.normative import NORMATIVE_FILE, NormativeTable
from anklegait.runtime.normative import STAGE2_CHOICES as RUNTIME_CHOICES

runner = CliRunner()


def test_train_writes_the_table_and_the_command_rewrites_it_byte_for_byte(
    tiny_frame: pd.DataFrame, tmp_path: Path
) -> None:
    assert STAGE2_CHOICES == RUNTIME_CHOICES
    train = write_dataset(tiny_frame, tmp_path / "train")
    model = tmp_path / "m"
    args = ["train", "--data", str(train), "--out", str(model), "--epochs", "1", "--width", "8"]
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    file = model / NORMATIVE_FILE
    assert "normative table: 50 phase bins" in res.output and file.is_file()
    verify(model)  # sealed
    table = NormativeTable.load(model)
    assert table.provenance["data"] == [str(train)] and table.provenance["n_phase_bins"] == 50
    ref = NormativeTable.from_dataset(read_datasets([train]))
    assert table.angle_deg.tolist() == ref.angle_deg.tolist()
    written = file.read_bytes()

    file.unlink()
    res = runner.invoke(app, ["stream", "--model", str(model), "--data", str(train)])
    assert res.exit_code != 0  # the manifest lists the table: a removed file is refused
    from anklegait.models.checksums import seal

    seal(model)
    for cmd in (
        ["stream", "--model", str(model), "--data", str(train)],
        ["export", "--model", str(model), "--out", str(tmp_path / "c"), "--no-m4f"],
        ["simulate", "--model", str(model), "--cycles", "1"],
        ["run", "--sim", "--model", str(model), "--duration", "0.1"],
    ):
        res = runner.invoke(app, [*cmd, "--stage2", "normative"])
        assert res.exit_code == 2, (cmd, res.output)
        assert str(file) in res.output, (cmd, res.output)
        assert "anklegait normative --model MODEL --data DATA" in res.output, res.output
    assert not (tmp_path / "c").exists()  # refused before anything is written
    res = runner.invoke(app, ["stream", "--model", str(model), "--data", str(train),
                              "--stage2", "oracle"])  # fmt: skip
    assert res.exit_code == 2 and "network, normative" in res.output

    res = runner.invoke(app, ["normative", "--model", str(model), "--data", str(train)])
    assert res.exit_code == 0, res.output
    assert file.read_bytes() == written  # what train writes, without retraining
    verify(model)
    out = tmp_path / "s.json"
    res = runner.invoke(app, ["stream", "--model", str(model), "--data", str(train),
                              "--stage2", "normative", "--json", str(out)])  # fmt: skip
    assert res.exit_code == 0, res.output
    assert json.loads(out.read_text())["stage2"] == "normative"
    res = runner.invoke(app, ["normative", "--model", str(tmp_path / "nope"), "--data", str(train)])
    assert res.exit_code == 2 and "not a model folder" in res.output

import json

import pandas as pd
import pytest

from anklegait.data.dataset import SIDECAR, Dataset, read_dataset, write_dataset
from anklegait.data.schema import DataFormatError


def test_roundtrip_and_pandas_reads_folder(tmp_path, tiny_frame):
    out = write_dataset(tiny_frame, tmp_path / "ds", provenance={"source": "unit test"})
    assert (out / SIDECAR).exists()
    assert len(list(out.glob("*.parquet"))) == 4
    back = read_dataset(out)
    assert len(back.frame) == len(tiny_frame)
    assert back.provenance == {"source": "unit test"}
    direct = pd.read_parquet(out)  # the documented contract: pandas reads the folder
    assert len(direct) == len(tiny_frame)
    assert set(tiny_frame.columns) <= set(direct.columns)
    meta = json.loads((out / SIDECAR).read_text())
    assert meta["n_samples"] == len(tiny_frame) and meta["format_version"] == 1


def test_trials_are_grouped_and_time_ordered(tiny_frame):
    ds = Dataset(tiny_frame.sample(frac=1.0, random_state=0))
    keys = [k for k, _ in ds.trials()]
    assert len(keys) == 4 and ("s2", "fast", "left") in keys
    for _, group in ds.trials():
        assert group["time_s"].is_monotonic_increasing


def test_corrupt_parquet_is_named(tmp_path, tiny_frame):
    out = write_dataset(tiny_frame, tmp_path / "ds")
    victim = sorted(out.glob("*.parquet"))[1]
    victim.write_bytes(victim.read_bytes()[:100])
    with pytest.raises(DataFormatError, match=victim.name):
        read_dataset(out)


def test_bad_file_contents_are_named(tmp_path, tiny_frame):
    out = tmp_path / "ds"
    out.mkdir()
    tiny_frame.drop(columns=["phase_pct"]).to_parquet(out / "a.parquet")
    with pytest.raises(DataFormatError, match=r"a\.parquet.*phase_pct"):
        read_dataset(out)
    with pytest.raises(DataFormatError, match="not a dataset folder"):
        read_dataset(tmp_path / "missing")


def test_concat_keeps_provenance(tiny_frame):
    a = Dataset(tiny_frame, {"name": "a"})
    b = Dataset(tiny_frame, {"name": "b"})
    pooled = Dataset.concat([a, b])
    assert len(pooled.frame) == 2 * len(tiny_frame)
    assert pooled.provenance["pooled"] == [{"name": "a"}, {"name": "b"}]

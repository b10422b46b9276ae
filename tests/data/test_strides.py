import numpy as np

from anklegait.data.dataset import Dataset
from anklegait.data.strides import mean_sd_by_speed, stride_curves, stride_ids
from anklegait.data.summary import summarize


def test_stride_ids_follow_phase_wraps(tiny_frame):
    ids = stride_ids(tiny_frame)
    valid = tiny_frame["stride_valid"].to_numpy()
    assert np.all(ids[~valid] == -1)
    one = tiny_frame[(tiny_frame.subject == "s1") & (tiny_frame.trial == "slow")]
    cycles = 50.0 / 60.0 * one["time_s"].to_numpy() + 0.2
    expected = len(np.unique(np.floor(cycles[one["stride_valid"].to_numpy()])))
    assert len(np.unique(ids[: len(one)][ids[: len(one)] >= 0])) == expected


def test_stride_curves_recover_the_sine(tiny_frame):
    curves = stride_curves(tiny_frame, ["ankle_angle_deg", "speed_mps"])
    assert curves.n_strides == len(np.unique(stride_ids(tiny_frame)[stride_ids(tiny_frame) >= 0]))
    expected = 10 * np.sin(2 * np.pi * curves.phase_frac + 1.0)
    groups = mean_sd_by_speed(curves, "ankle_angle_deg")
    assert set(groups) == {1.0, 3.0}
    mean, sd, n = groups[1.0]
    assert n == int(np.sum(curves.speed_mps == 1.0))
    assert n >= 6 and np.max(sd) < 0.6
    assert np.max(np.abs(mean - expected)) < 0.6
    # interior phases stay within the stride (the first/last grid points of a trial's
    # first/last stride interpolate towards the neighbouring stride in the frame, which may
    # be another trial)
    assert np.allclose(curves.values["speed_mps"][curves.speed_mps == 3.0][:, 5:-5], 3.0)


def test_summary(tiny_frame):
    s = summarize(Dataset(tiny_frame))
    assert s["subjects"] == 2 and s["trials"] == 4 and s["samples"] == len(tiny_frame)
    assert 0.49 < s["walk_share"] < 0.51
    assert s["strides"] == len(np.unique(stride_ids(tiny_frame)[stride_ids(tiny_frame) >= 0]))

"""Synthesise a small cohort, save it as a dataset folder, print its summary and plot it.

python examples/synthesize_and_plot.py --out out/example_synth --subjects 3 --seed 1
"""

from __future__ import annotations

import argparse
from pathlib import Path

from anklegait.data import read_dataset, write_dataset
from anklegait.data.summary import summarize
from anklegait.data.synth import synthesize_cohort
from anklegait.report.sections.data import plot_phase, summary_rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", type=Path, default=Path("out/example_synth"))
    parser.add_argument("--subjects", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    cohort = synthesize_cohort(n_subjects=args.subjects, speeds_mps=(0.8, 1.5, 3.0, 4.5),
                               ramps=False, seed=args.seed)  # fmt: skip
    folder = write_dataset(cohort, args.out / "dataset")
    back = read_dataset(folder)  # the same as pandas.read_parquet(folder) plus validation
    for name, value in summary_rows(summarize(back)):
        print(f"{name:28s} {value}")
    png = plot_phase(back, args.out / "phase.png")
    print(f"wrote {folder} and {png}")


if __name__ == "__main__":
    main()

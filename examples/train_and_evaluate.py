"""Train the default estimator on synthetic subjects and evaluate it on unseen ones.

python examples/train_and_evaluate.py --epochs 3 --seed 0
"""

from __future__ import annotations

import argparse

from anklegait.data.synth import synthesize_cohort
from anklegait.evaluation.metrics import compute_metrics
from anklegait.models.estimator import NetworkEstimator
from anklegait.models.networks import default_config


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--epochs", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    cohort = synthesize_cohort(n_subjects=4, speeds_mps=(1.0, 1.5, 2.5, 3.5), ramps=False,
                               seed=args.seed)  # fmt: skip
    test_subject = cohort.subjects[-1]
    is_test = cohort.frame["subject"].astype(str) == test_subject
    train, test = cohort.select(~is_test), cohort.select(is_test)

    config = default_config("ours", epochs=args.epochs)
    model = NetworkEstimator(config=config, seed=args.seed).fit(train)
    metrics = compute_metrics(test.frame, model.predict(test))
    print(f"held-out subject {test_subject}: {metrics['n_samples']} samples")
    for output, rmse in metrics["rmse"].items():
        print(f"  RMSE {output:20s} {rmse:8.3f}")


if __name__ == "__main__":
    main()

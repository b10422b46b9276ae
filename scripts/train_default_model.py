"""Rebuild the model that ships with the package (``--model default``).

Runs, in a temporary folder, the three commands a user would: ``anklegait data synth --out SYN
--seed 0``, ``anklegait data import-opensim SHARED --out REAL`` and ``anklegait train --data SYN
--data REAL --out MODEL --seed 0`` (train's defaults: the post-filter and the normative table
inside), then writes ``MODEL/training.json`` (the commands, versions, git revision, the SHA-256
of the recordings' MANIFEST) and re-seals the folder. About a minute of training on the project's 2-core
machine. Run from the repository root::

    .venv/bin/python scripts/train_default_model.py [--shared ../shared/data/opensim]
        [--out src/anklegait/models/pretrained/default] [--seed 0]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_OUT = ROOT / "src" / "anklegait" / "models" / "pretrained" / "default"


def _run(args: list[str], cwd: Path) -> None:
    print("$", " ".join(args), flush=True)
    code = "from anklegait.cli import main; main()"
    subprocess.run([sys.executable, "-c", code, *args], cwd=cwd, check=True)


def _git_revision() -> str | None:
    """HEAD, with ``+uncommitted`` when the working tree differs from it (outside the
    model folder this script writes)."""
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True)
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--", ".", f":!{DEFAULT_OUT.relative_to(ROOT)}"],
            cwd=ROOT,
            capture_output=True,
            text=True,
        )
    except OSError:
        return None
    rev = out.stdout.strip()
    return (rev + ("+uncommitted" if dirty.stdout.strip() else "")) or None


def main() -> None:
    """Parse the flags, train, record, seal."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--shared", type=Path, default=ROOT.parent / "shared" / "data" / "opensim")
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    manifest = a.shared / "MANIFEST.tsv"
    if not manifest.is_file():
        sys.exit(f"error: {manifest}: not found (pass --shared, the OpenSim recordings' folder)")
    commands = [
        ["data", "synth", "--out", "SYN", "--seed", "0"],
        ["data", "import-opensim", str(a.shared.resolve()), "--out", "REAL"],
        ["train", "--data", "SYN", "--data", "REAL", "--out", "MODEL", "--seed", str(a.seed)],
    ]
    with tempfile.TemporaryDirectory() as tmp:
        for cmd in commands:
            _run(cmd, Path(tmp))
        if a.out.exists():
            shutil.rmtree(a.out)
        shutil.copytree(Path(tmp) / "MODEL", a.out)
    import torch

    from anklegait import __version__
    from anklegait.models.checksums import seal

    record = {
        "commands": ["anklegait " + " ".join(c) for c in commands],
        "seed": a.seed,
        "anklegait_version": __version__,
        "torch_version": torch.__version__,
        "git_revision": _git_revision(),
        "recordings_manifest_sha256": hashlib.sha256(manifest.read_bytes()).hexdigest(),
        "rebuild": "python scripts/train_default_model.py",
    }
    (a.out / "training.json").write_text(json.dumps(record, indent=2) + "\n")
    seal(a.out)
    size = sum(f.stat().st_size for f in a.out.iterdir())
    print(f"wrote {a.out} ({size / 1024:.0f} KiB)")


if __name__ == "__main__":
    main()

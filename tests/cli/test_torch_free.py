"""The torch-free install (issue 23): ``pip install anklegait`` without the ``train`` extra.

Every check runs the command line in a subprocess whose import system refuses torch (a
meta-path finder: ``import torch`` raises ``ModuleNotFoundError``, as on a machine without
it) and asserts at exit that torch never got into ``sys.modules``. The runtime model is a
seeded random ``.npz`` (``tests/runtime/export/export_models.py``), saved without torch;
``--model default`` (the shipped model of the issue "A deployable default") is not tested
here until that model ships.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.runtime.export.export_models import random_model

REPO = Path(__file__).resolve().parents[2]

#: Runs ``anklegait`` with torch unimportable; exits with the command's status, or 99 when
#: torch was imported after all.
_LAUNCHER = """
import sys


class _NoTorch:
    def find_spec(self, name, path=None, target=None):
        if name == "torch" or name.startswith("torch."):
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return None


sys.meta_path.insert(0, _NoTorch())
from anklegait.cli import run

rc = run(sys.argv[1:])
if "torch" in sys.modules:
    print("torch was imported", file=sys.stderr)
    rc = 99
sys.exit(rc)
"""

#: Imports every module of the torch-free packages with torch unimportable.
_IMPORT_ALL = (
    _LAUNCHER.split("from anklegait.cli import run")[0]
    + """
import importlib
import pkgutil

for pkg in sys.argv[1:]:
    mod = importlib.import_module(pkg)
    for info in pkgutil.walk_packages(mod.__path__, pkg + "."):
        importlib.import_module(info.name)
assert "torch" not in sys.modules
"""
)

TORCH_FREE_PACKAGES = (
    "anklegait.cli",
    "anklegait.data",
    "anklegait.streaming",
    "anklegait.runtime",
    "anklegait.control",
    "anklegait.sim",
    "anklegait.hardware",
    "anklegait.spring",
    "anklegait.integrations.liveview",
)


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(REPO / "src")
    env.pop("ANKLEGAIT_DEBUG", None)
    return env


def no_torch(*args: str, timeout: float = 60.0) -> subprocess.CompletedProcess[str]:
    """``anklegait ARGS`` in a subprocess without torch."""
    return subprocess.run(
        [sys.executable, "-c", _LAUNCHER, *args],
        capture_output=True,
        text=True,
        env=_env(),
        timeout=timeout,
        check=False,
    )


def _ok(res: subprocess.CompletedProcess[str]) -> None:
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-4000:]


@pytest.fixture(scope="module")
def inputs(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """A runtime ``.npz`` (saved without torch) and a small synthetic dataset folder
    written by ``anklegait data synth`` without torch."""
    root = tmp_path_factory.mktemp("torch_free")
    model = random_model(width=16, seed=3).save(root / "model.npz")
    data = root / "data"
    synth = ["data", "synth", "--out", str(data), "--subjects", "1", "--speeds", "1.2"]
    _ok(no_torch(*synth, "--no-ramps", "--duration-s", "8"))
    return model, data


def test_the_torch_free_packages_import_every_module_without_torch() -> None:
    res = subprocess.run(
        [sys.executable, "-c", _IMPORT_ALL, *TORCH_FREE_PACKAGES],
        capture_output=True,
        text=True,
        env=_env(),
        timeout=120,
        check=False,
    )
    _ok(res)


def test_stream_without_torch(inputs: tuple[Path, Path], tmp_path: Path) -> None:
    model, data = inputs
    out = tmp_path / "stream.json"
    _ok(no_torch("stream", "--model", str(model), "--data", str(data), "--json", str(out)))
    metrics = json.loads(out.read_text())
    assert metrics["n_steps"] > 0
    assert "phase_pct" in metrics["rmse"]


@pytest.mark.skipif(shutil.which(os.environ.get("CC", "gcc")) is None, reason="no host C compiler")
def test_export_c_without_torch(inputs: tuple[Path, Path], tmp_path: Path) -> None:
    model, _ = inputs
    out = tmp_path / "c"
    res = no_torch(
        "export", "--model", str(model), "--format", "c", "--out", str(out), "--no-m4f",
        "--samples", "200",
    )  # fmt: skip
    _ok(res)
    assert (out / "anklegait_model.c").is_file() and (out / "anklegait_model.h").is_file()
    report = json.loads((out / "report.json").read_text())
    assert report["weight_format"] == "q15" and report["quant_reference_bit_exact"] is True
    assert report["host_max_scaled_error"] <= 0.05  # q15 against the float32 runtime


def test_simulate_without_torch(inputs: tuple[Path, Path], tmp_path: Path) -> None:
    model, _ = inputs
    out = tmp_path / "sim.json"
    _ok(no_torch("simulate", "--model", str(model), "--cycles", "2", "--json", str(out)))
    assert "runtime" in json.loads(out.read_text())["estimator_name"]


def test_run_sim_without_torch(inputs: tuple[Path, Path], tmp_path: Path) -> None:
    pytest.importorskip("serial")  # the hardware extra (pyserial) opens the ptys
    model, _ = inputs
    out = tmp_path / "run.json"
    res = no_torch(
        "run", "--sim", "--model", str(model), "--duration", "2", "--no-dashboard",
        "--log", str(tmp_path / "ticks.log"), "--json", str(out),
    )  # fmt: skip
    _ok(res)
    assert json.loads(out.read_text())["ticks"] > 0


#: Commands that need torch; their paths need not exist (the torch check comes first).
_NEEDS_TORCH = [
    ["train", "--data", "{data}", "--out", "{tmp}/m"],
    ["evaluate", "--model", "{tmp}/m", "--data", "{data}"],
    ["cv", "--data", "{data}", "--folds", "2"],
    ["personalize", "--model", "{tmp}/m", "--data", "{data}", "--out", "{tmp}/p"],
    ["calibrate", "--model", "{tmp}/m", "--data", "{data}", "--reference", "{data}",
     "--out", "{tmp}/c.json"],
    ["demo", "--tiny", "--out", "{tmp}/report", "--no-screenshot"],
]  # fmt: skip


@pytest.mark.parametrize("args", _NEEDS_TORCH, ids=lambda a: a[0])
def test_a_command_that_needs_torch_names_the_train_extra(
    args: list[str], inputs: tuple[Path, Path], tmp_path: Path
) -> None:
    _, data = inputs
    res = no_torch(*(a.format(data=data, tmp=tmp_path) for a in args))
    assert res.returncode == 1, res.stdout + res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, res.stderr
    assert lines[0].startswith(f"error: anklegait {args[0]} ")
    assert "pip install 'anklegait[train]'" in lines[0]
    assert "Traceback" not in res.stdout + res.stderr


def test_an_unguarded_torch_import_is_one_error_line_too(
    inputs: tuple[Path, Path], monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """A torch import that no ``require_torch()`` guards still ends as one ``error:`` line."""
    import anklegait.runtime.spec
    from anklegait.cli import run

    def no_torch_here(path: object) -> None:
        raise ModuleNotFoundError("No module named 'torch'", name="torch")

    monkeypatch.delenv("ANKLEGAIT_DEBUG", raising=False)
    monkeypatch.setattr(anklegait.runtime.spec, "load_runtime_model", no_torch_here)
    model, data = inputs
    assert run(["stream", "--model", str(model), "--data", str(data)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [
        "error: anklegait stream needs torch, which is not installed; "
        "install it with: pip install 'anklegait[train]'"
    ]


def test_torch_is_the_train_extra_not_a_dependency() -> None:
    import tomllib

    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    assert not [d for d in project["dependencies"] if d.startswith("torch")]
    extras = project["optional-dependencies"]
    assert extras["train"] == ["torch==2.13.0"]
    (everything,) = extras["all"]
    assert "train" in everything.split("[", 1)[1].rstrip("]").split(",")


@pytest.mark.parametrize(
    ("package", "name"),
    [("anklegait.models", "NetworkEstimator"), ("anklegait.evaluation", "refit_template_cv")],
)
def test_a_torch_backed_lazy_name_without_torch_names_the_extra(package: str, name: str) -> None:
    """Both packages' lazy APIs go through ``_extras.lazy_export``: a name whose module needs
    torch raises the missing-extra error, not a bare ModuleNotFoundError."""
    code = _LAUNCHER.split("from anklegait.cli import run")[0] + (
        "import importlib\n"
        "from anklegait._extras import MissingExtraError\n"
        f"pkg = importlib.import_module({package!r})\n"
        "try:\n"
        f"    getattr(pkg, {name!r})\n"
        "except MissingExtraError as exc:\n"
        "    print(exc)\n"
    )
    env = {**os.environ, "PYTHONPATH": str(REPO / "src")}
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert res.returncode == 0, res.stderr
    assert f"{package}.{name} needs torch" in res.stdout
    assert "pip install 'anklegait[train]'" in res.stdout

"""Every tutorial runs, with assertions on what it teaches."""

import importlib.util
import sys
from pathlib import Path

import pytest

import model

TUTORIALS = Path(__file__).resolve().parents[1] / "docs" / "tutorials"


def _load(name):
    spec = importlib.util.spec_from_file_location(name, TUTORIALS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def test_first_wrinkles(tmp_path, capsys):
    tutorial = _load("first_wrinkles")
    assert capsys.readouterr().out == ""  # importing has no side effects
    setup, records, x = tutorial.wrinkle(delta_max=0.05)
    last = records[-1]
    assert last["m"] == 8 and all(r["m"] == 8 for r in records)
    # alpha_in follows the FvK isometry tan a = sqrt(2 D)/(1 - D) (model.alpha_in_fvk)
    assert last["alpha_in"] == pytest.approx(model.alpha_in_fvk(last["delta"]), rel=0.05)
    energies = [r["energy"]["bending"] + r["energy"]["stretching"] for r in records]
    assert all(b > a for a, b in zip(energies, energies[1:], strict=False))
    text = tutorial.table(records)
    assert text.count("\n") == len(records)
    tutorial.plot(setup, records, x, str(tmp_path / "fig.png"))
    assert (tmp_path / "fig.png").stat().st_size > 0

"""``annulus buckle`` says when the smallest Delta_c lies on an end of the scanned range."""

import json

from annulus.cli import main
from annulus.cli.buckle import range_edge

#: A small, cheap sheet (the default mesh of buckle at 24 elements per wavelength).
SHEET = ["--w", "0.5", "--t", "1e-3"]


def test_range_edge():
    assert range_edge(10, range(10, 15)) == "lower"
    assert range_edge(14, range(10, 15)) == "upper"
    assert range_edge(12, range(10, 15)) is None
    assert range_edge(2, range(2, 15)) is None  # below m = 2 is only the tilt, reported apart
    assert range_edge(2, range(2, 3)) == "upper"  # one m scanned: nothing is known beyond it


def test_minimum_on_the_lower_end_is_said(capsys):
    """Delta_c rises from m = 10 on this sheet (so the scan's minimum is its lower end)."""
    assert main(["buckle", "--modes", "10..12", *SHEET, "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    deltas = [mode["delta_c"] for mode in record["modes"]]
    assert deltas == sorted(deltas)
    assert record["critical"] == {"m": 10, "delta_c": deltas[0]}
    assert record["scan"] == {"from": 10, "to": 12, "minimum_at_end": "lower"}
    assert main(["buckle", "--modes", "10..12", *SHEET]) == 0
    text = capsys.readouterr().out
    assert "m = 10 is the lower end of the scanned range 10..12" in text
    assert "--modes 2..12" in text

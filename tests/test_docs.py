"""The documentation site builds in strict mode (fast variant: tutorials not executed).

The full build (``mkdocs build``) also executes the tutorials; here they are run with
assertions by ``tests/test_tutorials.py`` instead.  Strict mode turns every warning — a
broken link or anchor, a docstring that documents a parameter its function does not have —
into a failed build.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _build(config: Path, site: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "ANNULUS_DOCS_EXECUTE": "false", "NO_MKDOCS_2_WARNING": "1"}
    return subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "-f", str(config), "-d", str(site)],
        capture_output=True, text=True, env=env, timeout=600, cwd=config.parent,
    )


def test_site_builds_strict_with_the_api_reference(tmp_path):
    built = _build(ROOT / "mkdocs.yml", tmp_path / "site")
    assert built.returncode == 0, built.stderr[-3000:]
    api = (tmp_path / "site" / "api" / "index.html").read_text()
    for name in ("annulus.sweep.run_sweep", "annulus.simulation.run_scene",
                 "annulus.solve.continuation.follow", "model.predictions.predictions"):
        assert f'id="{name}"' in api, name
    assert (tmp_path / "site" / "tutorials" / "first_wrinkles" / "index.html").exists()
    assert (tmp_path / "site" / "sweeps" / "index.html").exists()


def test_a_broken_link_fails_the_build(tmp_path):
    shutil.copytree(ROOT / "docs", tmp_path / "docs")
    shutil.copy(ROOT / "mkdocs.yml", tmp_path / "mkdocs.yml")
    (tmp_path / "docs" / "api.md").write_text("# API reference\n")  # no need to render it here
    with open(tmp_path / "docs" / "sweeps.md", "a") as page:
        page.write("\nSee [the missing page](no_such_page.md).\n")
    built = _build(tmp_path / "mkdocs.yml", tmp_path / "site")
    assert built.returncode != 0
    assert "no_such_page.md" in built.stderr

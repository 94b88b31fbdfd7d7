"""The documentation site builds in strict mode (fast variant: tutorials not executed).

The full build (``mkdocs build``) also executes the tutorials; here they are run with
assertions by ``tests/test_tutorials.py`` instead.  Strict mode turns every warning — a
broken link or anchor, a page missing from ``nav:``, a docstring that documents a parameter
its function does not have — into a failed build.  A page named in ``nav:`` that does not
exist (a tutorial included) fails these tests; none of them skips.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

from annulus.scenes.scene import scene_keys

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
    assert (tmp_path / "site" / "tutorials" / "05_inner_lame" / "index.html").exists()
    for page in _nav():
        if page.startswith("tutorials/") and page.endswith(".py"):
            html = tmp_path / "site" / "tutorials" / Path(page).stem / "index.html"
            assert html.exists(), f"{page} is in nav but was not built"
    assert (tmp_path / "site" / "sweeps" / "index.html").exists()
    keys = (tmp_path / "site" / "scene_keys" / "index.html").read_text()
    assert "scene-key-table" not in keys  # the hook replaced the marker
    for key in scene_keys():
        assert f"<code>{key.name}</code>" in keys, key.name


def _nav_pages(entries) -> list[str]:
    """Every page named in a ``nav:`` tree (strings, or one-key mappings to a page or list)."""
    pages = []
    for entry in entries:
        value = next(iter(entry.values())) if isinstance(entry, dict) else entry
        pages.extend(_nav_pages(value) if isinstance(value, list) else [value])
    return pages


def _nav() -> list[str]:
    import yaml

    class _Loader(yaml.SafeLoader):  # mkdocs.yml uses !ENV, which only mkdocs resolves
        pass

    _Loader.add_constructor("!ENV", lambda loader, node: None)
    return _nav_pages(yaml.load((ROOT / "mkdocs.yml").read_text(), Loader=_Loader)["nav"])


def test_every_page_of_the_navigation_exists():
    """A page named in nav, a tutorial included, is a file of docs/: missing fails, never skips."""
    nav = _nav()
    tutorials = [page for page in nav if page.startswith("tutorials/") and page.endswith(".py")]
    assert len(tutorials) == 8, tutorials
    missing = [page for page in nav if not (ROOT / "docs" / page).is_file()]
    assert missing == [], f"pages in mkdocs.yml's nav but not in docs/: {missing}"


def test_every_page_is_in_the_navigation():
    """Every Markdown page and tutorial of docs/ is reachable from nav."""
    nav = set(_nav())
    pages = {str(p.relative_to(ROOT / "docs")) for p in (ROOT / "docs").rglob("*.md")}
    pages |= {str(p.relative_to(ROOT / "docs")) for p in (ROOT / "docs" / "tutorials").glob("*.py")}
    missing = sorted(pages - nav)
    assert missing == [], f"pages of docs/ missing from mkdocs.yml's nav: {missing}"


def test_a_broken_link_fails_the_build(tmp_path):
    shutil.copytree(ROOT / "docs", tmp_path / "docs")
    shutil.copy(ROOT / "mkdocs.yml", tmp_path / "mkdocs.yml")
    (tmp_path / "docs" / "api.md").write_text("# API reference\n")  # no need to render it here
    with open(tmp_path / "docs" / "sweeps.md", "a") as page:
        page.write("\nSee [the missing page](no_such_page.md).\n")
    built = _build(tmp_path / "mkdocs.yml", tmp_path / "site")
    assert built.returncode != 0
    assert "no_such_page.md" in built.stderr

"""MkDocs hooks of the documentation build (mkdocs.yml ``hooks``).

The tutorials are executed at build time by mkdocs-jupyter in a kernel that inherits the
build's working directory, and a tutorial writes its figure there (``first_wrinkles.png``).
The build therefore runs in a scratch directory, so it leaves nothing in the checkout; every
path of the configuration is already absolute when these hooks run.
"""

import os
import tempfile

_state: dict = {}


def on_pre_build(config) -> None:
    _state["cwd"] = os.getcwd()
    _state["scratch"] = tempfile.TemporaryDirectory(prefix="annulus-docs-")
    os.chdir(_state["scratch"].name)


def _restore() -> None:
    if "cwd" in _state:
        os.chdir(_state.pop("cwd"))
        _state.pop("scratch").cleanup()


def on_post_build(config) -> None:
    _restore()


def on_build_error(error) -> None:
    _restore()

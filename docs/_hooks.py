"""MkDocs hooks of the documentation build (mkdocs.yml ``hooks``).

The docstrings use numpydoc's Sphinx roles (:func:`x`), which Markdown renders as
``:func:<code>x</code>``: the role is dropped (``~`` shows the last part only) and the name
becomes a cross-reference for mkdocs-autorefs, resolved when ``x`` is a documented fully
qualified name (else plain code).

The tutorials are executed at build time by mkdocs-jupyter in a kernel that inherits the
build's working directory, and a tutorial writes its figure there (``first_wrinkles.png``).
The build therefore runs in a scratch directory, so it leaves nothing in the checkout; every
path of the configuration is already absolute when these hooks run.
"""

import os
import re
import tempfile

_ROLE = re.compile(r":(?:func|class|meth|mod|data|attr|exc|obj):<code>(~?)([\w.]+)</code>")
_PLAIN_ROLE = re.compile(r":(?:math|ref|py:\w+):(?=<code>)")

_KEY_TABLE = "<!-- scene-key-table -->"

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


def _reference(match: re.Match) -> str:
    short, name = match.groups()
    title = name.rpartition(".")[2] if short else name  # Sphinx's ~: show the last part
    return f'<autoref identifier="{name}" optional><code>{title}</code></autoref>'


def on_page_markdown(markdown: str, page, config, files) -> str:
    """The scene keys' table, generated from the ``Scene`` fields (docs/scene_keys.md)."""
    if _KEY_TABLE in markdown:
        from annulus.scenes.scene import key_table

        markdown = markdown.replace(_KEY_TABLE, key_table())
    return markdown


def on_page_content(html: str, page, config, files) -> str:
    return _PLAIN_ROLE.sub("", _ROLE.sub(_reference, html))

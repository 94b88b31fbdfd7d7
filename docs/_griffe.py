"""A griffe extension of the API reference (mkdocs.yml, mkdocstrings ``extensions``).

numpydoc lets one entry describe several parameters (``w, t, E, nu : float``). griffe 2.4
gives every name of such an entry the default of the first name found in the signature, so
the reference showed ``t``, ``E`` and ``nu`` of ``Scene`` defaulting to ``1.0``. This
extension sets each parameter's default from its own signature entry. It runs after griffe's
``dataclasses`` extension (listed first in mkdocs.yml), which builds the dataclasses'
``__init__`` signatures.
"""

import griffe


class OwnDefaults(griffe.Extension):
    """Each documented parameter gets the default of its own signature entry."""

    def on_package(self, *, pkg: griffe.Module, **kwargs) -> None:
        for obj in _objects(pkg):
            if obj.docstring is None or not hasattr(obj, "parameters"):
                continue
            defaults = {p.name: p.default for p in obj.parameters}
            for section in obj.docstring.parsed:
                if section.kind is griffe.DocstringSectionKind.parameters:
                    for parameter in section.value:
                        parameter.value = defaults.get(parameter.name)


def _objects(obj: griffe.Object):
    yield obj
    for member in obj.members.values():
        if not member.is_alias:
            yield from _objects(member)

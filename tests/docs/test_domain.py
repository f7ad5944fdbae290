"""The site's Python domain (`IndexedPythonDomain`) resolves what Sphinx's own resolves, and
answers a name that matches no documented object without scanning every object."""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PAGE = """\
Page
====

.. py:module:: pkg.mod

.. py:function:: thing()

   A documented function.

.. py:class:: Box

   A documented class.

A suffix match :py:func:`.thing`, an exact one :py:class:`pkg.mod.Box`, a builtin
:py:class:`int` and a dotted name from elsewhere :py:class:`np.ndarray`.
"""


def build(tmp_path: Path, indexed: bool) -> tuple[str, list[tuple[str, bool]]]:
    """The page's HTML and every lookup the Python domain answered: (name, found)."""
    from sphinx.application import Sphinx
    from sphinx.domains.python import PythonDomain

    sys.path.insert(0, str(ROOT / "docs" / "_ext"))
    try:
        import gamellm_docs
    finally:
        sys.path.remove(str(ROOT / "docs" / "_ext"))
    source = tmp_path / ("indexed" if indexed else "plain")
    source.mkdir()
    (source / "conf.py").write_text("extensions = ['sphinx.ext.autodoc', 'gamellm_docs']\n")
    (source / "index.rst").write_text(PAGE)
    asked: list[tuple[str, bool]] = []
    domain = gamellm_docs.IndexedPythonDomain
    inner = domain.find_obj if indexed else PythonDomain.find_obj

    def recording(self, env, modname, classname, name, type, searchmode=0):
        found = inner(self, env, modname, classname, name, type, searchmode)
        asked.append((name, bool(found)))
        return found

    saved = domain.find_obj
    domain.find_obj = recording  # type: ignore[method-assign]
    sys.path.insert(0, str(ROOT / "docs" / "_ext"))
    try:
        app = Sphinx(
            str(source),
            str(source),
            str(source / "_build"),
            str(source / "_doctrees"),
            "html",
            status=None,
            warning=None,
            freshenv=True,
        )
        app.build()
        assert isinstance(app.env.get_domain("py"), domain)
        parts = app.env.get_domain("py").last_parts
    finally:
        domain.find_obj = saved  # type: ignore[method-assign]
        sys.path.remove(str(ROOT / "docs" / "_ext"))
    if indexed:
        assert parts is not None and {"thing", "Box", "mod"} <= parts
    return (source / "_build" / "index.html").read_text(encoding="utf-8"), asked


def test_the_indexed_domain_links_what_sphinx_links_and_finds_nothing_else(tmp_path):
    indexed, asked = build(tmp_path, indexed=True)
    plain, plain_asked = build(tmp_path, indexed=False)
    assert indexed == plain
    assert 'href="#pkg.mod.thing"' in indexed and 'href="#pkg.mod.Box"' in indexed
    assert asked == plain_asked  # the same answer to every lookup
    assert ("int", False) in asked and ("np.ndarray", False) in asked
    assert ("thing", True) in asked

"""The site's Python domain (`IndexedPythonDomain`) resolves what Sphinx's own resolves, and
answers a name that matches no documented object without scanning every object."""

from __future__ import annotations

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


def build(tmp_path: Path, indexed: bool, monkeypatch) -> tuple[str, list[tuple[str, bool]]]:
    """The page's HTML and every lookup the Python domain answered: (name, found)."""
    from sphinx.application import Sphinx
    from sphinx.domains.python import PythonDomain

    monkeypatch.syspath_prepend(str(ROOT / "docs" / "_ext"))
    import gamellm_docs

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

    with monkeypatch.context() as patch:
        patch.setattr(domain, "find_obj", recording)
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
    found = app.env.get_domain("py")
    assert isinstance(found, domain)
    if indexed:
        assert found.last_parts is not None and {"thing", "Box", "mod"} <= found.last_parts
    return (source / "_build" / "index.html").read_text(encoding="utf-8"), asked


def test_the_indexed_domain_links_what_sphinx_links_and_finds_nothing_else(tmp_path, monkeypatch):
    indexed, asked = build(tmp_path, True, monkeypatch)
    plain, plain_asked = build(tmp_path, False, monkeypatch)
    assert indexed == plain
    assert 'href="#pkg.mod.thing"' in indexed and 'href="#pkg.mod.Box"' in indexed
    assert asked == plain_asked  # the same answer to every lookup
    assert ("int", False) in asked and ("np.ndarray", False) in asked
    assert ("thing", True) in asked

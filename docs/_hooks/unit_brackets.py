"""MkDocs hook: docstrings written for Sphinx read well in the mkdocstrings API reference.

Two habits of hexopt's docstrings are not Markdown:

- units in square brackets (``[m]``, ``[rad/s]``, ``[N m]``, house style): in Markdown ``[m]``
  is a shortcut reference link, so mkdocstrings marks it as a cross-reference and ``mkdocs build
  --strict`` fails on the missing target. A required reference whose identifier is no dotted
  Python path is put back as the bracketed text it was;
- Sphinx roles (``:class:`~hexopt.api.PlanResult```, ``:func:`plan```): the role is dropped
  and the name becomes an optional cross-reference (a link when it is a full dotted path that
  the reference documents, plain code otherwise; ``~`` shows the last name only).

Both run on a page's HTML before autorefs resolves the references (its ``on_env``).
"""

from __future__ import annotations

import html
import re
from typing import Any

AUTOREF = re.compile(r"<autoref (?P<attrs>[^>]*)>(?P<title>.*?)</autoref>", flags=re.DOTALL)
IDENTIFIER = re.compile(r'identifier="(?P<id>[^"]*)"')
ROLE = re.compile(r":(?:class|func|meth|attr|mod|data|exc|obj|pep):<code>(?P<name>[^<]*)</code>")


def _unit_back_to_text(match: re.Match[str]) -> str:
    attrs = match.group("attrs")
    if re.search(r"(^|\s)optional(\s|$)", attrs):
        return match.group(0)  # annotations' names (str, bool): autorefs leaves them as text
    found = IDENTIFIER.search(attrs)
    identifier = html.unescape(found.group("id")) if found else ""
    if "." in identifier.strip(".") and " " not in identifier:
        return match.group(0)  # a dotted Python path: a real cross-reference
    return f"[{match.group('title')}]"


def _role_to_reference(match: re.Match[str]) -> str:
    name = html.unescape(match.group("name")).strip()
    target = name.lstrip("~")
    shown = target.rsplit(".", 1)[-1] if name.startswith("~") else target
    return (
        f'<autoref identifier="{html.escape(target)}" optional>'
        f"<code>{html.escape(shown)}</code></autoref>"
    )


def on_page_content(html_text: str, **kwargs: Any) -> str:
    """Units back to text, Sphinx roles to optional cross-references."""
    return ROLE.sub(_role_to_reference, AUTOREF.sub(_unit_back_to_text, html_text))

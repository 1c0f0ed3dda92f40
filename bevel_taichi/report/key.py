"""The report's key: a glossary of the labels and terms the page uses, and only those.

A reader meets UN, "label change", QP, D_KY or Floquet |µ|max on the page
without a definition at hand. :func:`with_key` reads the rendered page,
finds which of the known words it shows, and puts their definitions at
:data:`KEY_SLOT`, as a section the table of contents lists.

The analysis's words (motion labels, located kinds, the reasons of an
unresolved point) are defined once, in :mod:`bevel_taichi.analysis.glossary`,
and read here through its ``describe``; :data:`PAGE_TERMS` adds the few
words that only the report writes (the quantities in its tables and
figures).
"""

from __future__ import annotations

import html as html_lib
import re

from ..analysis import glossary

__all__ = ["ANALYSIS_WORDS", "KEY_SLOT", "PAGE_TERMS", "terms", "with_key"]

#: Where the key goes in the rendered page.
KEY_SLOT = "<!-- key -->"

#: The analysis's words the key may define, as the page writes them
#: (underscores read as spaces). "P<n>" stands for every period label.
ANALYSIS_WORDS = ("P<n>", "QP", "CH", "UN", "DIV", "FAIL", *glossary.KINDS, *glossary.REASONS)

#: Words only the report writes: (shown as, how the page spells it (a
#: regular expression over the page's text), meaning).
PAGE_TERMS = (
    ("label change", r"\blabel change\b",
     "a located point known only by the change of motion class on either side of it (no multiplier or "
     "amplitude evidence)"),
    ("smooth / non-smooth / unresolved", r"\b(?:(?:non-)?smooth|unresolved)\)",
     "whether the Floquet multipliers vary continuously across the point (smooth) or the orbit changed its "
     "contact pattern there, grazing a contact edge (non-smooth); unresolved: the multipliers miss their "
     "crossing point but the orbit touches no contact edge, so the kind is not settled"),
    ("splitting ~ |ω − ω_c|^p", r"splitting",
     "after a period doubling the doubled orbit's samples split apart as a power p of the distance from "
     "the critical ω_c: p = 1/2 for a smooth (supercritical) flip; a p far from 1/2 points to a "
     "non-smooth or impact-driven change"),
    ("λ₁", r"λ₁",
     "the largest Lyapunov exponent: the mean rate at which nearby trajectories separate; positive beyond "
     "its uncertainty means chaos"),
    ("D_KY", r"D_?KY",
     "the Kaplan–Yorke dimension of the attractor from its Lyapunov spectrum: 0 for an equilibrium, 1 for a "
     "periodic orbit, non-integer for a chaotic attractor"),
    ("Floquet |μ|max", r"Floquet \|[μµ]\|",
     "the largest modulus of the periodic orbit's Floquet multipliers: below 1 the orbit is stable, "
     "at 1 it bifurcates"),
    ("0-1 test K", r"0-1 test",
     "Gottwald and Melbourne's 0-1 test for chaos on the sampled signal: K near 0 regular, near 1 chaotic"),
    ("impacts (single-sided)", r"single-sided",
     "the teeth separate (x_n below the backlash b) and strike the drive flank again"),
    ("impacts (double-sided)", r"double-sided",
     "the teeth cross the whole backlash and strike the back flank too (x_n below −b)"),
    ("load factor", r"load factor",
     "the dynamic load factor max F / f_g: the largest dynamic mesh force over the static one"),
    ("hysteresis loop", r"hysteresis",
     "an ω interval where two orbits coexist: an up-sweep and a down-sweep follow different ones, and each "
     "jumps at its own end of the loop"),
    ("periodic window", r"periodic window",
     "an interval of periodic motion inside a chaotic band"),
    ("Poincaré samples", r"Poincaré",
     "the state sampled once per forcing period T = 2π/ω: one point for P1, n points for Pn, a cloud for "
     "QP or CH"),
)


def _text(page: str) -> str:
    """The page's visible text (styles and tags dropped, entities read)."""
    page = re.sub(r"<style.*?</style>|<title>.*?</title>", " ", page, flags=re.S)
    page = re.sub(r"</?(?:sub|sup)>", "", page)          # D<sub>KY</sub> reads DKY
    return html_lib.unescape(re.sub(r"<[^>]+>", " ", page))


def _pattern(word: str) -> str:
    if word == "P<n>":
        return r"\bP\d+\b"
    return r"(?<![\w-])" + re.escape(word.replace("_", " ")) + r"(?![\w-])"


#: Elements whose text is never linked to the key: links themselves, headings (the contents repeat
#: them), code, what is not running text, and the summary box's chips (``dd``: counts read at a glance).
_NO_LINK = {"a", "h1", "h2", "h3", "code", "pre", "style", "script", "title", "summary", "svg", "nav", "dd"}
_TAG = re.compile(r"<!--.*?-->|<(/?)([a-zA-Z][\w-]*)[^>]*?(/?)>", re.S)


def _link_first_uses(page: str, entries: list[dict]) -> str:
    """``page`` with the first use of each entry in its running text made a
    link to the entry's definition (``<a class="term" href="#key-...">``)."""
    pending = {e["id"]: re.compile(e["pattern"]) for e in entries}
    body = page.find("<body")
    if body < 0 or not pending:
        return page
    out, depth, pos = [page[:body]], 0, body
    for m in _TAG.finditer(page, body):
        text = page[pos:m.start()]
        if depth == 0 and text.strip() and pending:
            hits = sorted((found.start(), found.end(), ident) for ident, rx in pending.items()
                          if (found := rx.search(text)))
            taken, end = [], -1
            for start, stop, ident in hits:      # the earliest, not overlapping
                if start >= end:
                    taken.append((start, stop, ident))
                    end = stop
            for start, stop, ident in reversed(taken):
                text = f'{text[:start]}<a class="term" href="#{ident}">{text[start:stop]}</a>{text[stop:]}'
                del pending[ident]
        out.append(text)
        closing, name, self_closing = m.group(1), (m.group(2) or "").lower(), m.group(3)
        if name in _NO_LINK and not self_closing:
            depth = max(0, depth - 1) if closing else depth + 1
        out.append(m.group(0))
        pos = m.end()
    out.append(page[pos:])
    return "".join(out)


def terms(page: str) -> list[dict]:
    """The key's entries for ``page``: every analysis word and page term
    its text shows, each once ({"term", "id", "meaning"}), in the order of
    :data:`ANALYSIS_WORDS` then :data:`PAGE_TERMS`."""
    text = _text(page)
    out = []
    for word in ANALYSIS_WORDS:
        if re.search(_pattern(word), text):
            shown = "P1, P2, …, Pn" if word == "P<n>" else word.replace("_", " ")
            meaning = glossary.LABELS["P<n>"] if word == "P<n>" else glossary.describe(word)
            out.append({"term": shown, "id": "key-" + re.sub(r"\W+", "-", shown).strip("-").lower(),
                        "meaning": meaning, "pattern": _pattern(word)})
    for shown, pattern, meaning in PAGE_TERMS:
        if re.search(pattern, text):
            out.append({"term": shown, "id": "key-" + re.sub(r"\W+", "-", shown).strip("-").lower(),
                        "meaning": meaning, "pattern": pattern})
    return out


def with_key(page: str, env) -> str:
    """``page`` with its key (template ``_key.html.j2``) at KEY_SLOT, and
    the first use of each term linked to it."""
    if KEY_SLOT not in page:
        return page
    found = terms(page)
    before, after = page.split(KEY_SLOT, 1)
    key = env.get_template("_key.html.j2").render(terms=found) if found else ""
    return _link_first_uses(before, found) + key + after

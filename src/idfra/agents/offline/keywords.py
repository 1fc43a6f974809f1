"""Which archetype a target name asks for, and what else the name says about the design.

The tables live in the package data file ``keywords.toml``: ``[synonyms]`` maps each
archetype to the phrases that name it, ``[traits]`` maps a trait (a long neck, a cake) to
the words that ask for it. Matching is case- and punctuation-insensitive and works on
words and word pairs ("Taj Mahal", "ceiling-fan", "Dining table set"); the first archetype
whose phrase occurs wins, longer phrases before shorter ones, so "ceiling fan" is a fan,
not a ceiling.
"""

from __future__ import annotations

import re
from typing import Any

from idfra.agents.offline.tables import TableError, load_table

FALLBACK = "monument"
TABLE_FILE = "keywords.toml"


def parse_word_lists(data: dict[str, Any], section: str) -> dict[str, tuple[str, ...]]:
    """``section`` of a parsed table: names mapped to lists of non-empty strings."""
    table = data.get(section)
    if not isinstance(table, dict):
        raise TableError(f"{TABLE_FILE}: expected a [{section}] table")
    lists: dict[str, tuple[str, ...]] = {}
    for name, words in table.items():
        if not isinstance(words, list) or not all(isinstance(w, str) and w for w in words):
            raise TableError(
                f"{TABLE_FILE}: [{section}] {name} must be a list of non-empty strings"
            )
        lists[name] = tuple(words)
    return lists


_TABLES = load_table(TABLE_FILE)
# archetype -> phrases that name it (lower case, words separated by single spaces)
SYNONYMS: dict[str, tuple[str, ...]] = parse_word_lists(_TABLES, "synonyms")
# trait -> words that ask for it anywhere in the lower-cased target name
TRAITS: dict[str, tuple[str, ...]] = parse_word_lists(_TABLES, "traits")

_WORD = re.compile(r"[a-z0-9]+")


def normalise(name: str) -> str:
    """Lower case words separated by single spaces ("Taj-Mahal!" -> "taj mahal")."""
    return " ".join(_WORD.findall(name.lower()))


def _forms(word: str) -> set[str]:
    """A word and the singulars it may be the plural of ("houses" -> house, hous)."""
    forms = {word}
    if len(word) > 3 and word.endswith("s") and not word.endswith("ss"):
        forms.add(word[:-1])
        if word.endswith("es"):
            forms.add(word[:-2])
        if word.endswith("ies"):
            forms.add(word[:-3] + "y")
    return forms


def _phrase_index() -> list[tuple[str, str]]:
    pairs = [(phrase, arche) for arche, phrases in SYNONYMS.items() for phrase in phrases]
    # longest phrase first: "ceiling fan" before "fan", "dining table set" before "table"
    return sorted(pairs, key=lambda pair: (-len(pair[0].split()), -len(pair[0])))


_PHRASES = _phrase_index()


def match(target: str) -> tuple[str, str | None]:
    """The archetype a target name asks for and the phrase that matched it.

    Names the table lacks get ``(FALLBACK, None)``.
    """
    words = normalise(target).split()
    forms = [_forms(w) for w in words]
    joined = "".join(words)
    for phrase, arche in _PHRASES:
        wanted = phrase.split()
        if joined == "".join(wanted):
            return arche, phrase
        for start in range(len(words) - len(wanted) + 1):
            if all(w in forms[start + k] for k, w in enumerate(wanted)):
                return arche, phrase
    return FALLBACK, None


def archetype_for(target: str) -> str:
    """The archetype a target name asks for, or ``FALLBACK`` for names the table lacks."""
    return match(target)[0]


def has_trait(target: str, trait: str) -> bool:
    """Whether a word of ``trait`` occurs in the lower-cased target name.

    Raises:
        KeyError: ``trait`` is not in the table's ``[traits]``.
    """
    if trait not in TRAITS:
        raise KeyError(f"no trait {trait!r} in {TABLE_FILE}; known: {sorted(TRAITS)}")
    text = target.lower()
    return any(word in text for word in TRAITS[trait])

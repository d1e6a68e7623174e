"""Goals in the planner's terms, from PDDL atoms or a short phrase expanded through the ontology."""

from __future__ import annotations

import re
from collections.abc import Collection, Sequence

from .._errors import InvalidInputError, UnknownNameError
from ..spatial import Ontology
from ._domain import Fact, check_pddl_name

__all__ = ["parse_goal"]

_AND = re.compile(r"^\(\s*and(?=[\s(])")
_ATOM = re.compile(r"\(\s*([^()\s]+)((?:\s+[^()\s]+)*)\s*\)")
_PUT = re.compile(r"^(?:put|place|move|bring) (?:all )?(?:the )?(\S+) (?:in|into|on|onto|to) "
                  r"(?:the )?(\S+)$")
_GIVE = re.compile(r"^(?:give|hand|pass) (?:over )?(?:all )?(?:the )?(\S+) to (?:the )?(\S+)$")


def parse_goal(goal: str | Sequence[str | Sequence[str]], *, ontology: Ontology,
               objects: Collection[str]) -> tuple[Fact, ...]:
    """The conjunction of atoms a goal asks for.

    Parameters
    ----------
    goal : str or sequence
        PDDL atoms (``"(at milk fridge)"``, ``"(and (at milk fridge) (at beer fridge))"``), a
        sequence of atoms as text or tuples, or a phrase: ``"put the food in the fridge"``
        (one ``(at x fridge)`` per seen object ``x`` at or below ``food`` in the ontology; a
        class may be named in the plural, ``"put the drinks in the fridge"``) or
        ``"give the milk to the partner"`` (``(has partner milk)``).
    ontology : Ontology
        Expands a class named in a phrase.
    objects : collection of str
        Labels of the objects in the scene, which a class in a phrase stands for.
    """
    if isinstance(goal, str):
        text = " ".join(goal.strip().lower().split())
        facts = _from_phrase(text, ontology, objects) if not text.startswith("(") \
            else _from_atoms(text)
    elif isinstance(goal, Sequence) and goal:
        facts = [fact for entry in goal for fact in
                 (_from_atoms(entry.lower()) if isinstance(entry, str) else [_fact(entry)])]
    else:
        raise InvalidInputError(
            f"goal must be PDDL atoms, a phrase or a list of atoms, got {goal!r}")
    if not facts:
        raise InvalidInputError(f"goal must name at least one atom, got {goal!r}")
    return tuple(dict.fromkeys(facts))


def _fact(entry: object) -> Fact:
    if isinstance(entry, str) or not isinstance(entry, Sequence) or len(entry) < 1:
        raise InvalidInputError(f"goal atoms must be (predicate, argument, ...), got {entry!r}")
    return tuple(check_pddl_name("goal atom entries", word) for word in entry)


def _from_atoms(text: str) -> list[Fact]:
    body = text.strip()
    if match := _AND.match(body):
        if not body.endswith(")"):
            raise InvalidInputError(f"goal {text!r} is not balanced PDDL")
        body = body[match.end():-1]
    atoms = [(m.group(1), *m.group(2).split()) for m in _ATOM.finditer(body)]
    if _ATOM.sub("", body).strip():
        raise InvalidInputError(
            f"goal {text!r} must be positive atoms like (at milk fridge), optionally in (and ...)")
    return [_fact(atom) for atom in atoms]


def _from_phrase(text: str, ontology: Ontology, objects: Collection[str]) -> list[Fact]:
    if match := _PUT.match(text):
        return [("at", o, check_pddl_name("location", match.group(2)))
                for o in _expand(match.group(1), ontology, objects)]
    if match := _GIVE.match(text):
        return [("has", check_pddl_name("person", match.group(2)), o)
                for o in _expand(match.group(1), ontology, objects)]
    raise InvalidInputError(
        f"goal phrase {text!r} must read 'put the <object or class> in the <location>'"
        " or 'give the <object or class> to the <person>'")


def _expand(word: str, ontology: Ontology, objects: Collection[str]) -> list[str]:
    seen = sorted(objects)
    if word in seen:
        return [word]
    if word.endswith("s") and word[:-1] in ontology.children:  # a class in the plural
        word = word[:-1]
    try:
        ontology.check_known(word)
    except UnknownNameError:
        raise UnknownNameError(
            f"goal names unknown object {word!r}: neither seen nor a label of"
            f" {ontology.title}; seen objects: {seen}") from None
    if word not in ontology.children:  # an instance: the executive decides if it is grounded
        return [word]
    matching = [o for o in seen if ontology.matches(word, o)]
    if not matching:
        raise UnknownNameError(f"goal names {word!r} but no seen object is one; seen: {seen}")
    return matching

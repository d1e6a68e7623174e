"""A parent-child ontology of object labels, for ontological generalisation (S2)."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from types import MappingProxyType
from typing import Any

from .._errors import FileFormatError, InvalidInputError, UnknownNameError

__all__ = ["Ontology"]


def _norm(label: str, name: str = "label") -> str:
    if not isinstance(label, str) or not label.strip():
        raise InvalidInputError(f"{name} must be a non-empty string, got {label!r}")
    return label.strip().lower()


@dataclass(frozen=True)
class Ontology:
    """Classes and instances linked by parent -> children relations (labels are lower case).

    Parameters
    ----------
    children : mapping of str to sequence of str
        ``{"food": ["drink", "bread"], "drink": ["milk"]}``; a label may have one parent only.
    name : str
        What the ontology is called in messages (``"kitchen"``); empty: unnamed.
    """

    children: Mapping[str, tuple[str, ...]]
    name: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.children, Mapping):
            raise InvalidInputError(f"children must be a mapping, got {type(self.children)}")
        clean: dict[str, tuple[str, ...]] = {}
        parent: dict[str, str] = {}
        for key, kids in self.children.items():
            if isinstance(kids, str) or not isinstance(kids, Sequence):
                raise InvalidInputError(f"children[{key!r}] must be a list of labels, got {kids!r}")
            key = _norm(key, "children key")
            clean[key] = tuple(_norm(k, f"children[{key!r}]") for k in kids)
            for kid in clean[key]:
                if kid in parent and parent[kid] != key:
                    raise InvalidInputError(
                        f"label {kid!r} has two parents: {parent[kid]!r} and {key!r}")
                parent[kid] = key
        self._check_acyclic(clean, parent)
        if not isinstance(self.name, str):
            raise InvalidInputError(f"name must be a string, got {self.name!r}")
        object.__setattr__(self, "children", MappingProxyType(clean))
        object.__setattr__(self, "name", self.name.strip())

    @property
    def title(self) -> str:
        """``ontology 'kitchen'``, or ``the ontology`` when unnamed: how messages name it."""
        return f"ontology {self.name!r}" if self.name else "the ontology"

    @staticmethod
    def _check_acyclic(children: Mapping[str, Sequence[str]], parent: Mapping[str, str]) -> None:
        for label in children:
            seen = {label}
            node = label
            while node in parent:
                node = parent[node]
                if node in seen:
                    raise InvalidInputError(f"the ontology has a cycle through {label!r}")
                seen.add(node)

    @classmethod
    def kitchen(cls) -> Ontology:
        """The default kitchen ontology shipped as ``spatial/data/kitchen_ontology.json``."""
        data = resources.files("comotion.spatial").joinpath("data/kitchen_ontology.json")
        text = data.read_text()
        return cls.from_dict(json.loads(text))

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Ontology:
        if not isinstance(data, Mapping) or not isinstance(data.get("children"), Mapping):
            raise FileFormatError("an ontology file needs a 'children' mapping")
        return cls(data["children"], str(data.get("name", "")))

    def to_dict(self) -> dict[str, Any]:
        children = {k: list(v) for k, v in self.children.items()}
        return {"children": children, **({"name": self.name} if self.name else {})}

    def descendants(self, label: str) -> frozenset[str]:
        """``label`` and every label below it (a leaf gives itself)."""
        label = _norm(label)
        found = {label}
        stack = [label]
        while stack:
            for kid in self.children.get(stack.pop(), ()):
                if kid not in found:
                    found.add(kid)
                    stack.append(kid)
        return frozenset(found)

    def ancestors(self, label: str) -> tuple[str, ...]:
        """The parents of ``label`` from its parent up to the root."""
        label = _norm(label)
        parents = {kid: key for key, kids in self.children.items() for kid in kids}
        chain = []
        while label in parents:
            label = parents[label]
            chain.append(label)
        return tuple(chain)

    def matches(self, query: str, label: str) -> bool:
        """True when ``label`` is ``query`` or lies below it."""
        return _norm(label) in self.descendants(query)

    def check_known(self, label: str) -> str:
        """Return the normalised ``label`` or raise ``UnknownNameError`` if it is nowhere."""
        label = _norm(label)
        known = set(self.children) | {k for kids in self.children.values() for k in kids}
        if label not in known:
            raise UnknownNameError(f"label {label!r} is not in {self.title}")
        return label

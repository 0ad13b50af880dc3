"""Choices among named items, exported as FMI 2.0 Enumeration types.

A block's choice (the controller's mode, the friction model, the tracker's
track state) is one :class:`Enumeration`, defined beside the code that acts
on it. The model code works with the item names; an FMU declares the
variable as ``<Enumeration declaredType=...>`` with the type in
``<TypeDefinitions>`` (:meth:`Enumeration.type_definition`), and a host
reads and sets it as an FMI Integer, the item's value (FMI 2.0 accesses
enumerations through ``fmi2GetInteger``/``fmi2SetInteger``). The values
are the items' positions, from 0. Plain Python, no pythonfmu: a model
package may import it, and the pythonfmu slave (:mod:`.fmu_slave`) and the
native FMU writer (``gimbal_build.native_fmu``) write the same XML from it.
"""
from collections.abc import Iterator
from dataclasses import dataclass
from xml.etree.ElementTree import Element, SubElement


@dataclass(frozen=True)
class Enumeration:
    """A named list of choices: one FMI 2.0 ``SimpleType`` with an ``Enumeration``.

    Iterating, ``in`` and ``len`` see the item names, so a model tests
    ``name in FRICTION_MODELS`` as with a tuple of names.

    Attributes
    ----------
    name : str
        The declared type's name (``SimpleType name``, the variables'
        ``declaredType``).
    items : tuple of (str, str)
        ``(item name, description)`` in value order: item ``i`` has value ``i``.
    description : str
        What the choice is (``SimpleType description``).
    """

    name: str
    items: tuple
    description: str = ""

    def __post_init__(self):
        names = [n for n, _ in self.items]
        if not names or len(set(names)) != len(names) or any(n != n.strip().lower() for n in names):
            raise ValueError(f"{self.name}: items must be distinct, lower-case, unpadded names: {names}")

    @property
    def names(self) -> tuple:
        """The item names, in value order."""
        return tuple(n for n, _ in self.items)

    def __iter__(self) -> Iterator[str]:
        return iter(self.names)

    def __contains__(self, name) -> bool:
        return name in self.names

    def __len__(self) -> int:
        return len(self.items)

    def value(self, name: str) -> int:
        """The FMI value of the item ``name`` (its position); KeyError if none."""
        try:
            return self.names.index(name)
        except ValueError:
            raise KeyError(f"{self.name} has no item {name!r} ({self.listing()})") from None

    def item(self, value: int) -> str:
        """The name of the item with FMI value ``value``; KeyError if none."""
        if isinstance(value, int) and not isinstance(value, bool) and 0 <= value < len(self.items):
            return self.items[value][0]
        raise KeyError(f"{self.name} has no item of value {value!r} ({self.listing()})")

    def parse(self, value) -> str | None:
        """The item name that ``value`` chooses, or None.

        ``value`` is an item name (blanks around it and letter case ignored)
        or an item's FMI value (an ``int``, or a float equal to one, as a
        master may hand over any number); anything else is None.
        """
        if isinstance(value, str):
            name = value.strip().lower()
            return name if name in self.names else None
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if isinstance(value, int) and not isinstance(value, bool) and 0 <= value < len(self.items):
            return self.items[value][0]
        return None

    def listing(self) -> str:
        """``"dahl = 0, lugre = 1, none = 2"``: the items with their values, for messages."""
        return ", ".join(f"{n} = {i}" for i, (n, _) in enumerate(self.items))

    def problem(self, value) -> str:
        """Why ``value`` chooses no item (for a ParameterError)."""
        return f"must be one of {self.listing()}, got {value!r}"

    def type_definition(self) -> Element:
        """The ``<SimpleType>`` element of ``<TypeDefinitions>`` (FMI 2.0, section 2.2.3)."""
        attrs = {"name": self.name}
        if self.description:
            attrs["description"] = self.description
        simple = Element("SimpleType", attrs)
        enum = SubElement(simple, "Enumeration")
        for value, (name, text) in enumerate(self.items):
            item = {"name": name, "value": str(value)}
            if text:
                item["description"] = text
            SubElement(enum, "Item", item)
        return simple


def type_definitions(types) -> Element | None:
    """``<TypeDefinitions>`` of ``types`` (Enumerations; each once, sorted by name), or None if empty.

    Raises
    ------
    ValueError
        When two different types share a name.
    """
    by_name = {}
    for t in types:
        if by_name.setdefault(t.name, t) != t:
            raise ValueError(f"two different types are named {t.name!r}")
    if not by_name:
        return None
    defs = Element("TypeDefinitions")
    for name in sorted(by_name):
        defs.append(by_name[name].type_definition())
    return defs

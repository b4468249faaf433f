"""The counterbalanced order of the three motion mappings over the subjects (§3.3.2).

"Each of the six possible motion mapping orders was tested by two subjects to minimize the
effects of learning and fatigue." Subject ``i`` gets order ``i mod 6`` of the six permutations,
so any multiple of six subjects sees every order equally often and every mapping equally often
in every position.
"""

from __future__ import annotations

from itertools import permutations

from teleoplab.errors import ConfigError

#: The three mappings of chapter 3, by the names used in logs, tables and figures.
CARTESIAN = "cartesian"
POPULATION = "population_vs"
INDIVIDUAL = "individual_vs"
MAPPINGS: tuple[str, ...] = (CARTESIAN, POPULATION, INDIVIDUAL)

#: Labels for reports and figures.
MAPPING_LABELS = {
    CARTESIAN: "Cartesian scaling",
    POPULATION: "population-fit variable similarity",
    INDIVIDUAL: "individually-fit variable similarity",
}

#: The six orders, in a fixed (lexicographic) sequence.
ORDERS: tuple[tuple[str, ...], ...] = tuple(permutations(MAPPINGS))


def order_for_subject(index: int) -> tuple[str, ...]:
    """The mapping order of subject ``index`` (0-based)."""
    if index < 0:
        raise ConfigError(f"subject index must be >= 0, got {index}")
    return ORDERS[index % len(ORDERS)]


def parse_order(text: str) -> tuple[str, ...]:
    """An explicit order such as ``"cartesian,individual_vs,population_vs"``."""
    names = tuple(part.strip() for part in text.split(",") if part.strip())
    unknown = [n for n in names if n not in MAPPINGS]
    if unknown or sorted(names) != sorted(MAPPINGS):
        raise ConfigError(
            f"a mapping order names each of {', '.join(MAPPINGS)} once; got {text!r}"
            + (f" (unknown: {', '.join(unknown)})" if unknown else "")
        )
    return names

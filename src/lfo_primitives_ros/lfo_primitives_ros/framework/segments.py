"""How well recognised primitive instances agree with labels of what was intended.

Task-generic: a segment is a kind and a time span. A recognised segment agrees with a labelled one
when their kinds are the same and both boundaries lie within the tolerance; each label is matched
at most once, and the agreement is the matched count over the larger of the two counts, so that
both missed and invented instances count against it. The same holds per kind (each kind's matched
count over the larger of its recognised and labelled counts), and :func:`confusion` says what became
of each label: which kind was recognised over its span, or none.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

__all__ = ['NONE', 'Agreement', 'Segment', 'agreement', 'confusion', 'labelled_segments']

NONE = '-'
"""The kind of a segment with no counterpart, in :func:`confusion`."""


@dataclass(frozen=True, slots=True)
class Segment:
    kind: str
    start_ns: int
    end_ns: int


@dataclass(frozen=True, kw_only=True)
class Agreement:
    matched: int
    recognised: int
    labelled: int
    worst_boundary_s: float
    """Largest boundary difference among the matched pairs."""
    kinds: frozenset[str]
    """Kinds among the recognised segments."""
    by_kind: dict[str, tuple[int, int, int]]
    """Per kind among either: (matched, recognised, labelled)."""

    @property
    def fraction(self) -> float:
        return self.matched / max(self.recognised, self.labelled, 1)

    def kind_fraction(self, kind: str) -> float:
        matched, recognised, labelled = self.by_kind.get(kind, (0, 0, 0))
        return matched / max(recognised, labelled, 1)


def labelled_segments(labels: Iterable[tuple[int, str]], end_ns: int) -> list[Segment]:
    """Label changes ``(stamp_ns, kind)`` in time order as segments; the last one lasts until ``end_ns``."""
    ordered = list(labels)
    ends = [stamp for stamp, _ in ordered[1:]] + [end_ns]
    return [Segment(kind, start, end) for (start, kind), end in zip(ordered, ends, strict=True) if end > start]


def _boundary_error_ns(a: Segment, b: Segment) -> int:
    return max(abs(a.start_ns - b.start_ns), abs(a.end_ns - b.end_ns))


def _pairs(recognised: Sequence[Segment], labelled: Sequence[Segment], tolerance_s: float, *,
           same_kind: bool) -> list[tuple[Segment, Segment]]:
    """Recognised segments paired with labels within the tolerance at both ends, each label at most once."""
    tolerance_ns = tolerance_s * 1e9
    free = list(labelled)
    pairs = []
    for segment in recognised:
        for label in free:
            if (label.kind == segment.kind or not same_kind) and _boundary_error_ns(segment, label) <= tolerance_ns:
                free.remove(label)
                pairs.append((segment, label))
                break
    return pairs


def agreement(recognised: Sequence[Segment], labelled: Sequence[Segment], *, tolerance_s: float) -> Agreement:
    pairs = _pairs(recognised, labelled, tolerance_s, same_kind=True)
    matched = Counter(label.kind for _, label in pairs)
    counts = Counter(s.kind for s in recognised), Counter(s.kind for s in labelled)
    kinds = sorted(set(counts[0]) | set(counts[1]))
    return Agreement(matched=len(pairs), recognised=len(recognised), labelled=len(labelled),
                     worst_boundary_s=max((_boundary_error_ns(a, b) / 1e9 for a, b in pairs), default=0.0),
                     kinds=frozenset(s.kind for s in recognised),
                     by_kind={kind: (matched[kind], counts[0][kind], counts[1][kind]) for kind in kinds})


def confusion(recognised: Sequence[Segment], labelled: Sequence[Segment], *, tolerance_s: float) -> Counter[tuple[str, str]]:
    """(recognised kind, labelled kind) -> count, pairing segments whose boundaries agree within the tolerance.

    Segments of the same kind are paired first (as :func:`agreement` pairs them), then the rest by
    their boundaries alone; a label with no recognised segment counts as ``(NONE, kind)``, a
    recognised segment with no label as ``(kind, NONE)``.
    """
    same = _pairs(recognised, labelled, tolerance_s, same_kind=True)
    rest_recognised = [s for s in recognised if all(s is not a for a, _ in same)]
    rest_labelled = [s for s in labelled if all(s is not b for _, b in same)]
    other = _pairs(rest_recognised, rest_labelled, tolerance_s, same_kind=False)
    table = Counter((a.kind, b.kind) for a, b in [*same, *other])
    table.update((s.kind, NONE) for s in rest_recognised if all(s is not a for a, _ in other))
    table.update((NONE, s.kind) for s in rest_labelled if all(s is not b for _, b in other))
    return table

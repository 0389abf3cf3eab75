"""How well recognised primitive instances agree with labels of what was intended.

Task-generic: a segment is a kind and a time span. A recognised segment agrees with a labelled one
when their kinds are the same and both boundaries lie within the tolerance; each label is matched
at most once, and the agreement is the matched count over the larger of the two counts, so that
both missed and invented instances count against it.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

__all__ = ['Agreement', 'Segment', 'agreement', 'labelled_segments']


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

    @property
    def fraction(self) -> float:
        return self.matched / max(self.recognised, self.labelled, 1)


def labelled_segments(labels: Iterable[tuple[int, str]], end_ns: int) -> list[Segment]:
    """Label changes ``(stamp_ns, kind)`` in time order as segments; the last one lasts until ``end_ns``."""
    ordered = list(labels)
    ends = [stamp for stamp, _ in ordered[1:]] + [end_ns]
    return [Segment(kind, start, end) for (start, kind), end in zip(ordered, ends, strict=True) if end > start]


def agreement(recognised: Sequence[Segment], labelled: Sequence[Segment], *, tolerance_s: float) -> Agreement:
    tolerance_ns = tolerance_s * 1e9
    free = list(labelled)
    matched, worst = 0, 0.0
    for segment in recognised:
        for label in free:
            error = max(abs(segment.start_ns - label.start_ns), abs(segment.end_ns - label.end_ns))
            if label.kind == segment.kind and error <= tolerance_ns:
                free.remove(label)
                matched += 1
                worst = max(worst, error / 1e9)
                break
    return Agreement(matched=matched, recognised=len(recognised), labelled=len(labelled), worst_boundary_s=worst,
                     kinds=frozenset(s.kind for s in recognised))

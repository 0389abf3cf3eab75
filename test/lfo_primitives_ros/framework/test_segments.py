"""Agreement between recognised segments and labels: kind and both boundaries, each label once."""

from __future__ import annotations

from lfo_primitives_ros.framework.segments import NONE, Segment, agreement, confusion, labelled_segments

S = 1_000_000_000


def test_label_changes_become_segments_ending_at_the_next_change() -> None:
    assert labelled_segments([(0, 'a'), (2 * S, 'b')], 5 * S) == [Segment('a', 0, 2 * S), Segment('b', 2 * S, 5 * S)]


def test_boundaries_within_the_tolerance_agree_and_beyond_it_do_not() -> None:
    labels = [Segment('a', 0, 2 * S), Segment('b', 2 * S, 5 * S)]
    close = agreement([Segment('a', 0, int(2.15 * S)), Segment('b', int(2.15 * S), 5 * S)], labels, tolerance_s=0.2)
    assert close.matched == 2 and close.fraction == 1.0 and abs(close.worst_boundary_s - 0.15) < 1e-9
    late = agreement([Segment('a', 0, int(2.3 * S)), Segment('b', int(2.3 * S), 5 * S)], labels, tolerance_s=0.2)
    assert late.matched == 0


def test_a_wrong_kind_an_invented_and_a_missed_instance_all_count_against() -> None:
    labels = [Segment('a', 0, 2 * S), Segment('b', 2 * S, 5 * S)]
    assert agreement([Segment('b', 0, 2 * S), Segment('b', 2 * S, 5 * S)], labels, tolerance_s=0.2).fraction == 0.5
    invented = [Segment('a', 0, 2 * S), Segment('b', 2 * S, 5 * S), Segment('b', 5 * S, 6 * S)]
    assert agreement(invented, labels, tolerance_s=0.2).fraction == 2 / 3
    assert agreement([Segment('a', 0, 2 * S)], labels, tolerance_s=0.2).fraction == 0.5
    assert agreement([Segment('a', 0, 2 * S), Segment('a', 0, 2 * S)], labels[:1], tolerance_s=0.2).matched == 1


def test_agreement_per_kind_counts_each_kinds_misses_and_inventions() -> None:
    labels = [Segment('a', 0, 2 * S), Segment('b', 2 * S, 5 * S), Segment('a', 5 * S, 6 * S)]
    result = agreement([Segment('a', 0, 2 * S), Segment('a', 2 * S, 5 * S), Segment('a', 5 * S, 6 * S)], labels,
                       tolerance_s=0.2)
    assert result.by_kind == {'a': (2, 3, 2), 'b': (0, 0, 1)}
    assert result.kind_fraction('a') == 2 / 3 and result.kind_fraction('b') == 0.0 and result.kind_fraction('c') == 0.0


def test_the_confusion_table_says_what_each_label_was_recognised_as() -> None:
    labels = [Segment('a', 0, 2 * S), Segment('b', 2 * S, 5 * S), Segment('a', 5 * S, 6 * S), Segment('b', 6 * S, 9 * S)]
    recognised = [Segment('a', 0, 2 * S), Segment('a', 2 * S, 5 * S),  # right; a b taken for an a
                  Segment('a', int(5.5 * S), 6 * S),  # too late: no label of its span
                  Segment('b', 6 * S, 9 * S)]
    assert confusion(recognised, labels, tolerance_s=0.2) == {('a', 'a'): 1, ('a', 'b'): 1, ('b', 'b'): 1,
                                                              ('a', NONE): 1, (NONE, 'a'): 1}

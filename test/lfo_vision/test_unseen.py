"""What a person starting a cell is told, once, when the tracker cannot find what it was configured for; and the
frames it counts as never arrived."""

from __future__ import annotations

import dataclasses

import numpy as np

from lfo_sim_bridge.maze.render import MazeRenderer, RenderParams
from lfo_vision.blobs import ColourRange
from lfo_vision.lens import Lens
from lfo_vision.tracker import BlobTracker, FrameGaps, TrackerParams, UnseenWatch

from .conftest import CAMERA, LAYOUT, shipped_tracker_params

FRAME_NS = round(1e9 / 60)


Told = tuple[int, str | None, bool, str]


def _told(params: TrackerParams, render: RenderParams, *, images: int, marble_until: int = 0) -> list[Told]:
    """(image, name, was found, explanation) for each report over ``images`` images of the marble at rest."""
    renderer = MazeRenderer(LAYOUT, CAMERA, render, np.random.default_rng(0))
    tracker = BlobTracker(params, Lens(CAMERA.matrix))
    watch = UnseenWatch([spec.name for spec in params.objects])
    told = []
    for i in range(images):
        image = renderer.render((0.0, 0.0), LAYOUT.start if i < marble_until else None)
        for name, was_found in watch.observe(tracker.process(image, (i + 1) * FRAME_NS)):
            told.append((i, name, was_found, tracker.explain_unseen(image, name)))
    return told


def test_an_object_whose_colour_range_sees_nothing_is_told_once_with_the_range() -> None:
    [marble] = shipped_tracker_params().objects
    green = dataclasses.replace(marble, colour=ColourRange(low=(80, 100, 100), high=(95, 255, 255)))  # nothing is cyan
    told = _told(shipped_tracker_params(objects=(green,)), RenderParams(), images=250, marble_until=250)
    assert told == [(119, 'marble', False, "marble's colour range (HSV [80, 100, 100]..[95, 255, 255]) matches no pixel "
                                             'of the image')]


def test_an_object_of_the_wrong_size_is_told_with_the_blobs_its_range_sees() -> None:
    [marble] = shipped_tracker_params().objects
    too_large = dataclasses.replace(marble, min_area_px=2000.0, max_area_px=4000.0)
    [(_, name, was_found, why)] = _told(shipped_tracker_params(objects=(too_large,)), RenderParams(), images=130,
                                        marble_until=130)
    assert (name, was_found) == ('marble', False)
    assert 'blob(s) of about' in why and '2000-4000 px' in why


def test_covered_markers_are_told_once_and_objects_are_not_blamed_for_them() -> None:
    told = _told(shipped_tracker_params(), RenderParams(hidden_markers=(0, 1)), images=250, marble_until=250)
    [(image, name, was_found, why)] = told
    assert (image, name, was_found) == (119, None, False)
    assert why.startswith("the markers' colour range") and '2 blob(s)' in why


def test_an_object_seen_then_gone_is_told_as_not_seen_and_a_tracked_one_never() -> None:
    assert _told(shipped_tracker_params(), RenderParams(), images=200, marble_until=200) == []
    [(image, name, was_found, _)] = _told(shipped_tracker_params(), RenderParams(), images=200, marble_until=30)
    assert (image, name, was_found) == (30 + 119, 'marble', True)


def test_frames_that_never_arrived_are_counted_from_the_gaps_in_the_stamps() -> None:
    gaps = FrameGaps()
    # A 60 Hz camera: frames 0-9 arrive, 10-14 do not (one gap of 5), 15-19 arrive, 21 and 23 go missing
    # alone (two gaps of 1); then the simulator restarts its clock, and from there every frame arrives.
    arrived = [*range(10), *range(15, 20), 20, 22, 24, 25]
    for frame in arrived:
        gaps.observe(frame * FRAME_NS)
    for frame in range(30):
        gaps.observe(1_000 + frame * FRAME_NS)
    assert (gaps.missed, gaps.gaps, gaps.longest) == (7, 3, 5)

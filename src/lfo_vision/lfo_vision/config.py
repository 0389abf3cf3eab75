"""Tracker settings from parameter values, as the node declares them or as its YAML file holds them.

One conversion serves the ``blob_tracker`` node (its declared parameters) and everything that
runs the tracker without ROS (tests, benchmarks, the experiment harness) from the same
``config/<cell>/vision.yaml``, so they cannot drift apart.

Where the markers are on the surface is the surface's own description where it has one: the maze's
layout file lists its corner markers, and ``layout`` names it (as every maze node's ``layout`` does), so
vision keeps no copy of them to fall out of step when the layout changes. A cell whose surface file
has none (the hockey table: its markers are vision's, the simulator draws them from vision's file)
lists them in ``markers``.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from lfo_msgs_py.config import resolve_config_path
from lfo_msgs_py.paramfile import node_parameters
from lfo_vision.blobs import ColourRange
from lfo_vision.tracker import ObjectSpec, TrackerParams

__all__ = ['load_tracker_params', 'surface_markers', 'tracker_params']

# Left to the dataclasses' defaults when absent, so the node (which declares them with those
# defaults) and everything reading a file without them track alike.
_OPTIONAL = ('frame_id', 'calibration_period_s', 'lost_after_s', 'search_px', 'acceleration_noise', 'measurement_noise',
             'min_markers', 'marker_max_aspect', 'marker_search_px', 'marker_min_area_px', 'marker_max_area_px',
             'marker_radius_m', 'min_visible', 'marker_max_elongation', 'marker_max_spread_error', 'impact_gate')
_OBJECT_OPTIONAL = ('min_area_px', 'max_area_px', 'max_aspect', 'disc_radius_m')


def _colour(values: Mapping[str, Any], prefix: str) -> ColourRange:
    try:
        return ColourRange(low=tuple(values[f'{prefix}hsv_low']), high=tuple(values[f'{prefix}hsv_high']))
    except ValueError as error:
        raise ValueError(f"parameter '{prefix}hsv_low/high': {error}") from None


def surface_markers(values: Mapping[str, Any]) -> list[float]:
    """The markers' surface positions (m), flat (x0, y0, x1, y1, ...): the ``layout`` file's ``markers``
    ([x, y] each; a relative path is in the installed config directory), or the ``markers`` parameter.

    ValueError naming the file for one that cannot be read or lists no markers, or when both or neither are given.
    """
    given, layout = list(values.get('markers') or []), values.get('layout') or ''
    if given and layout:
        raise ValueError(f"parameters 'markers' and 'layout': give the markers once, not in both (layout {layout})")
    if not layout:
        if not given:
            raise ValueError("parameter 'markers' or 'layout': where the surface's markers are (m), or the layout "
                             'file listing them')
        markers = given
    else:
        try:
            document = yaml.safe_load(resolve_config_path(layout).read_text())
        except (OSError, yaml.YAMLError) as error:  # ConfigNotFound too
            raise ValueError(f"parameter 'layout': cannot read the markers from {layout}: {error}") from None
        listed = document.get('markers') if isinstance(document, dict) else None
        if not isinstance(listed, list) or not all(isinstance(m, list) and len(m) == 2 for m in listed):
            raise ValueError(f"parameter 'layout': {layout} lists no markers as [[x, y], ...]")
        markers = [c for m in listed for c in m]
    if len(markers) < 8 or len(markers) % 2 or not all(isinstance(c, (int, float)) and not isinstance(c, bool)
                                                      for c in markers):
        raise ValueError(f"parameter 'markers': expected x, y of 4 or more markers, got {markers}")
    return [float(c) for c in markers]


def tracker_params(values: Mapping[str, Any]) -> TrackerParams:
    """TrackerParams from flat parameter names (``markers`` or ``layout``, ``marble.hsv_low``, ...)."""
    markers = surface_markers(values)
    pixels = list(values.get('marker_pixels') or [])
    if pixels and len(pixels) != len(markers):
        raise ValueError(f"parameter 'marker_pixels': expected u, v of each of the {len(markers) // 2} markers, "
                         f'got {len(pixels)} values')
    heights = tuple(float(h) for h in values.get('marker_heights_m') or ())
    if heights and len(heights) != len(markers) // 2:
        raise ValueError(f"parameter 'marker_heights_m': expected the height of each of the {len(markers) // 2} markers, "
                         f'got {len(heights)} values')
    if 'min_markers' in values and not 3 <= values['min_markers'] <= len(markers) // 2:
        raise ValueError(f"parameter 'min_markers': must be 3 to the {len(markers) // 2} markers, got {values['min_markers']}")
    reference_points, reference_bgr = list(values.get('reference_points') or []), list(values.get('reference_bgr') or [])
    if len(reference_points) % 2 or len(reference_bgr) != len(reference_points) // 2 * 3:
        raise ValueError(f"parameters 'reference_points' and 'reference_bgr': expected x, y of each point and b, g, r of its "
                         f'colour, got {len(reference_points)} and {len(reference_bgr)} values')
    objects = tuple(
        ObjectSpec(name=name, colour=_colour(values, f'{name}.'), radius_m=float(values[f'{name}.radius_m']),
                   **{key: float(values[f'{name}.{key}']) for key in _OBJECT_OPTIONAL if f'{name}.{key}' in values})
        for name in values['objects']
    )
    return TrackerParams(
        markers=tuple((markers[i], markers[i + 1]) for i in range(0, len(markers), 2)),
        marker_pixels=tuple((pixels[i], pixels[i + 1]) for i in range(0, len(pixels), 2)) or None,
        marker_heights_m=heights, marker_colour=_colour(values, 'marker_'), objects=objects,
        reference_points=tuple((reference_points[i], reference_points[i + 1]) for i in range(0, len(reference_points), 2)),
        reference_bgr=tuple(tuple(reference_bgr[i:i + 3]) for i in range(0, len(reference_bgr), 3)),
        **{key: values[key] for key in _OPTIONAL if key in values},
    )


def load_tracker_params(path: str | Path, *, node: str = 'blob_tracker') -> TrackerParams:
    """TrackerParams from a ROS parameter file's ``<node>: ros__parameters:`` section."""
    document = yaml.safe_load(Path(path).read_text())
    return tracker_params(node_parameters(document, node))

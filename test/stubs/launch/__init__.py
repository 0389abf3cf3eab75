"""Stand-in for launch: records the entities a launch file returns."""

from collections.abc import Iterable


class LaunchDescription:
    def __init__(self, initial_entities: Iterable[object] | None = None) -> None:
        self.entities = list(initial_entities or [])

"""Stand-ins for the launch actions the project's launch files use."""


class SetEnvironmentVariable:
    def __init__(self, name: str, value: str) -> None:
        self.name, self.value = name, value


class Shutdown:
    def __init__(self, *, reason: str = 'reason not given') -> None:
        self.reason = reason


# The keyword arguments launch.actions.ExecuteProcess accepts (through launch_ros Node's **kwargs).
EXECUTE_PROCESS_KWARGS = frozenset({
    'additional_env', 'cwd', 'emulate_tty', 'log_cmd', 'name', 'on_exit', 'output', 'prefix',
    'respawn', 'respawn_delay', 'respawn_max_retries', 'shell', 'sigkill_timeout', 'sigterm_timeout',
})

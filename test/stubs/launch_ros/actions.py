"""Stand-in for launch_ros.actions.Node: records its arguments."""

from launch.actions import EXECUTE_PROCESS_KWARGS


class Node:
    def __init__(
        self, *, executable, package=None, name=None, namespace=None, exec_name=None,
        parameters=None, remappings=None, ros_arguments=None, arguments=None, **kwargs,
    ) -> None:
        unknown = set(kwargs) - EXECUTE_PROCESS_KWARGS
        if unknown:
            raise TypeError(f'Node() got unexpected keyword arguments {sorted(unknown)}')
        self.executable, self.package, self.name, self.namespace = executable, package, name, namespace
        self.parameters, self.remappings, self.arguments = parameters or [], remappings or [], arguments
        self.respawn = kwargs.get('respawn', False)
        self.respawn_delay = kwargs.get('respawn_delay')
        self.on_exit = kwargs.get('on_exit')
        self.output = kwargs.get('output')
        self.prefix = kwargs.get('prefix')

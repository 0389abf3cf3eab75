"""``cell``: start a cell's nodes as separate processes from its description.

    cell maze_sim                         # until Ctrl-C, or until a required node exits
    cell maze_sim --duration 30           # stop cleanly after 30 s
    cell my_cells/lab.yaml --config-dir my_config
    cell maze_sim --dry-run [--json]      # print the command lines, start nothing
    cell maze_agent --params-file maze/narrow.yaml   # every node also given this file, after its own

``--params-file`` plays a cell in another setting without another cell file: its ``/**`` entries reach every
node declaring the parameter (the maze's layout), its node-named ones that node (the selector's database).
It comes after each node's own files and before the cell's ``parameters:``, which still win.

Exit codes: 0 a clean stop; 1 a required node exited or a node failed; 2 the description or an
executable is wrong (nothing was started).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import shlex
import sys
import tempfile
from pathlib import Path

from lfo_bringup.description import CellDescription, CellDescriptionError, dds_profile_path, load_cell
from lfo_bringup.supervisor import CellSupervisor, ExecutableNotFound, NodeProcess, plan

EXIT_BAD_DESCRIPTION = 2


def _positive(text: str) -> float:
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f'{text} is not a positive number of seconds')
    return value


def cell_environment(config_dir: Path) -> dict[str, str]:
    """The nodes' environment: ours, plus the project's DDS profile unless one is already chosen."""
    env = dict(os.environ)
    env.setdefault('FASTRTPS_DEFAULT_PROFILES_FILE', str(dds_profile_path(config_dir)))
    env['PYTHONUNBUFFERED'] = '1'
    return env


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog='cell', description=__doc__.split('\n\n')[0])
    parser.add_argument('cell', help='a cell name from config/cells (maze_sim) or the path of a cell YAML file')
    parser.add_argument('--config-dir', type=Path, help='where parameter files are resolved (default: the installed config/)')
    parser.add_argument('--duration', type=_positive, help='stop the cell cleanly after this many seconds')
    parser.add_argument('--stop-timeout', type=_positive, default=10.0,
                        help='seconds a node gets to exit after SIGINT before SIGTERM (default 10)')
    parser.add_argument('--params-file', action='append', default=[], metavar='FILE',
                        help='a parameter file given to every node after its own (relative: in the config directory); '
                             'may be repeated')
    parser.add_argument('--dry-run', action='store_true', help='print the command lines and start nothing')
    parser.add_argument('--json', action='store_true', help='with --dry-run: print the plan as JSON')
    args = parser.parse_args(argv)

    # A dry run's command lines must stay runnable, so its override files are kept.
    overrides = tempfile.mkdtemp(prefix='cell-') if args.dry_run else None
    with tempfile.TemporaryDirectory(prefix='cell-') as run_dir:
        try:
            cell = with_params_files(load_cell(args.cell, config_dir=args.config_dir), args.params_file)
            processes = plan(cell, overrides_dir=Path(overrides or run_dir))
        except (CellDescriptionError, ExecutableNotFound) as error:
            print(f'[cell] error: {error}', file=sys.stderr)
            sys.exit(EXIT_BAD_DESCRIPTION)
        _run(cell, processes, args)


def with_params_files(cell: CellDescription, names: list[str]) -> CellDescription:
    """The cell with every node also given these parameter files, after its own."""
    files = []
    for name in names:
        path = (cell.config_dir / name).resolve()
        if not path.is_file():
            raise CellDescriptionError(f'--params-file {name!r} does not exist (looked for {path})')
        files.append(path)
    return dataclasses.replace(cell, nodes=tuple(dataclasses.replace(node, params_files=(*node.params_files, *files))
                                                 for node in cell.nodes))


def _run(cell: CellDescription, processes: list[NodeProcess], args: argparse.Namespace) -> None:
    """Print the plan or supervise the cell; exits non-zero when the cell did not stop cleanly."""
    env = cell_environment(cell.config_dir)
    if args.dry_run:
        if args.json:
            print(json.dumps({'cell': cell.name, 'env': {'FASTRTPS_DEFAULT_PROFILES_FILE': env['FASTRTPS_DEFAULT_PROFILES_FILE']},
                              'nodes': [p.as_json() for p in processes]}, indent=2))
        else:
            for process in processes:
                print(shlex.join(process.command))
        return

    supervisor = CellSupervisor(processes=processes, env=env, out=sys.stdout, stop_timeout_s=args.stop_timeout)
    supervisor.log(f"cell '{cell.name}' from {cell.source}: {len(processes)} node(s)")
    code = supervisor.run(duration_s=args.duration)
    if code:
        sys.exit(code)

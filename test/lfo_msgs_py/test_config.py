"""Relative file parameters resolve in the config directory the ament index names, or fail saying where they looked."""

from __future__ import annotations

from pathlib import Path

import pytest

from lfo_msgs_py.config import RESOURCE_TYPE, ConfigNotFound, config_dir, resolve_config_path
from support.ros_graph import INSTALL, REPO_ROOT


def _prefix(root: Path, package: str, config: str) -> Path:
    """An install prefix where ``package`` registers ``config`` (relative to the prefix) as the config directory."""
    index = root / 'share' / 'ament_index' / 'resource_index' / RESOURCE_TYPE
    index.mkdir(parents=True)
    (index / package).write_text(f'{config}\n')
    return root


def test_a_relative_path_is_found_in_the_installed_config() -> None:
    assert config_dir() == INSTALL / 'lfo_bringup' / 'share' / 'lfo_bringup' / 'config'
    calibration = resolve_config_path('maze/camera.yaml')
    assert calibration.read_text() == (REPO_ROOT / 'config' / 'maze' / 'camera.yaml').read_text()


def test_an_absolute_path_is_taken_as_given(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv('AMENT_PREFIX_PATH', '')
    assert resolve_config_path('/somewhere/layout.yaml') == Path('/somewhere/layout.yaml')


def test_the_directory_a_package_registers_is_the_config(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    prefix = _prefix(tmp_path / 'site', 'site_bringup', 'share/site_bringup/config')
    (prefix / 'share' / 'site_bringup' / 'config' / 'maze').mkdir(parents=True)
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(prefix))
    assert resolve_config_path('maze/layout.yaml') == prefix / 'share' / 'site_bringup' / 'config' / 'maze' / 'layout.yaml'


def test_without_an_installed_config_the_error_names_the_path_and_where_it_looked(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(tmp_path))
    with pytest.raises(ConfigNotFound) as error:
        resolve_config_path('maze/camera.yaml')
    message = str(error.value)
    assert "'maze/camera.yaml'" in message and 'no package registers one' in message
    assert str(tmp_path / 'share' / 'ament_index' / 'resource_index' / 'lfo_config') in message


def test_two_registered_configs_are_refused_by_name(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    first = _prefix(tmp_path / 'a', 'a_bringup', 'share/a_bringup/config')
    second = _prefix(tmp_path / 'b', 'b_bringup', 'share/b_bringup/config')
    monkeypatch.setenv('AMENT_PREFIX_PATH', f'{first}:{second}')
    with pytest.raises(ConfigNotFound, match=r'2 register one \(a_bringup, b_bringup\)'):
        config_dir()


def test_a_registered_directory_that_is_missing_is_named(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(_prefix(tmp_path, 'gone', 'share/gone/config')))
    with pytest.raises(ConfigNotFound, match=f'gone registers {tmp_path}/share/gone/config as the config directory'):
        config_dir()

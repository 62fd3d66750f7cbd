"""launch/snake.launch.py loaded against stand-ins of the launch API (launch_ros is not on
PyPI): each action records its arguments, LaunchConfiguration reads a context dict."""

from __future__ import annotations

import importlib.util
import sys
import types
from pathlib import Path

LAUNCH_FILE = Path(__file__).resolve().parents[1] / 'launch' / 'snake.launch.py'


class Action:
    def __init__(self, *args, **kw) -> None:
        self.args, self.kw = args, kw


class Config:
    def __init__(self, name: str) -> None:
        self.name = name

    def perform(self, context) -> str:
        return context[self.name]


STUBS = {'launch': ['LaunchDescription'],
         'launch.actions': ['DeclareLaunchArgument', 'EmitEvent', 'OpaqueFunction',
                            'RegisterEventHandler'],
         'launch.event_handlers': ['OnProcessExit'], 'launch.events': ['Shutdown'],
         'launch_ros.actions': ['Node']}


def load_launch_file(monkeypatch, name: str = 'snake_launch') -> types.ModuleType:
    """The launch file as a module, the launch API stubbed in sys.modules (monkeypatch)."""
    for mod, names in STUBS.items():
        m = types.ModuleType(mod)
        for n in names:
            setattr(m, n, type(n, (Action,), {}))
        monkeypatch.setitem(sys.modules, mod, m)
    subs = types.ModuleType('launch.substitutions')
    subs.LaunchConfiguration = Config
    monkeypatch.setitem(sys.modules, 'launch.substitutions', subs)
    monkeypatch.setitem(sys.modules, 'launch_ros', types.ModuleType('launch_ros'))
    spec = importlib.util.spec_from_file_location(name, LAUNCH_FILE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod

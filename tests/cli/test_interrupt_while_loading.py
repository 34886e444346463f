"""A Ctrl-C while a command's module is imported (lazily) is an interrupt: exit 130, one line, no traceback.

Seen in CI: the boundary named the command (which imports its module) before it installed its guard, so
a SIGINT during that import ended in a traceback and exit 1.
"""

import typer.main

from smqtool.cli import _lazy, app


def test_a_ctrl_c_while_a_command_module_loads_exits_130(monkeypatch, capsys):
    def interrupted_import(name, into):
        raise KeyboardInterrupt

    monkeypatch.setattr(_lazy, "_load", interrupted_import)
    monkeypatch.setitem(_lazy.COMMANDS, "not-loaded-yet", _lazy.CommandEntry("smqtool.cli.allocate", "A command."))
    group = typer.main.get_command(app)
    code = group.main(["not-loaded-yet"], standalone_mode=False)
    err = capsys.readouterr().err
    assert code == 130
    assert err.strip().splitlines() == ["interrupted: no partial output was kept"]

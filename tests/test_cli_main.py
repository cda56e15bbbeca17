"""The `graphrt` dispatcher: usage errors exit 2 with the right command's usage."""
from __future__ import annotations

import pytest

from graphrt.cli.main import COMMANDS, main


def test_unknown_option_of_a_subcommand_shows_that_subcommand_usage(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["validate", "--bogus", "graphs/"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "usage: graphrt validate" in err
    assert "graphrt validate: error: unrecognized arguments: --bogus" in err


def test_unknown_top_level_option_and_no_command(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--bogus"])
    assert exc.value.code == 2
    assert "usage: graphrt [-h]" in capsys.readouterr().err
    assert main([]) == 2


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_every_listed_command_is_available(name, capsys):
    with pytest.raises(SystemExit) as exc:
        main([name, "--help"])
    assert exc.value.code == 0
    assert f"usage: graphrt {name}" in capsys.readouterr().out

"""``planner serve`` as a command: a port that cannot be had is bad input
(exit 2, what to do), found before any worker starts."""

from __future__ import annotations

import socket

import pytest

from planner.cli import main


def test_a_port_in_use_is_bad_input_with_a_hint(capsys):
    pytest.importorskip("uvicorn")
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        assert main(["serve", "--port", str(port)]) == 2
    err = capsys.readouterr().err
    assert f"cannot listen on 127.0.0.1:{port}" in err and "--port" in err


def test_the_serve_options_are_checked_before_anything_starts(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["serve", "--workers", "0"])
    assert exc.value.code == 2
    assert "--workers" in capsys.readouterr().err

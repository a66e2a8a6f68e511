"""``--json`` on every command: stdout holds only the JSON document (parsed with json.loads),
everything else goes to stderr -- Python prints and compiled code writing to fd 1 alike."""

import json
import os

import pytest

import exurail.cli.conicity as conicity_command
from exurail.cli import main
from exurail.cli.options import emit_json
from exurail.cli.parser import build_parser


def _commands():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    return sub.choices


def test_every_command_has_json():
    cmds = _commands()
    assert set(cmds) >= {"geometry", "conicity", "rig", "run", "compare", "sweep"}
    for name, p in cmds.items():
        opts = {o for a in p._actions for o in a.option_strings}
        assert "--json" in opts, f"exurail {name} has no --json"


def _argv(name, tmp):
    return {
        "geometry": ["geometry", "--y-range", "-0.002", "0.002", "--ga-range", "0", "0",
                     "--step-y", "0.0005", "--out", str(tmp / "g")],
        "conicity": ["conicity", "--amplitude", "0.002", "0.003"],
        "rig": ["rig", "--method", "conicity", "--y", "0.002", "--yaw", "0.001", "--speed",
                "5", "--spin-rate", "10.87", "--wheel-load", "40000", "--load", "per-wheel"],
        "run": ["run", "--method", "conicity", "--profile", "new", "--set", "distance_m=1",
                "--set", "irregularities=none", "--out", str(tmp / "r")],
        "compare": ["compare", "--seeds", "1", "--profile", "new", "--set", "distance_m=20", "--out",
                    str(tmp / "c")],
        "sweep": ["sweep", "--speeds", "5", "--scales", "1", "--distance", "1", "--processes",
                  "1", "--out", str(tmp / "s")],
    }[name]


@pytest.mark.parametrize("name", ["geometry", "conicity", "rig", "run", "compare", "sweep"])
def test_json_stdout_is_only_the_document(name, tmp_path, capfd):
    assert name in _commands()
    rc = main(_argv(name, tmp_path) + ["--json"])
    out = capfd.readouterr()
    assert rc == 0, out.err
    doc = json.loads(out.out)           # the whole of stdout is one JSON document
    assert isinstance(doc, (dict, list)) and doc
    assert out.out.count("\n") == 1     # and nothing else, not even an empty line
    if name == "rig":
        for side in ("left", "right"):
            assert doc[side]["vertical_force_N"] == pytest.approx(40000, rel=1e-6)
    if name in ("run", "compare", "sweep", "geometry"):
        assert out.err.strip(), "the human-readable log goes to stderr"


def test_json_sends_every_other_write_to_stderr(monkeypatch, capfd):
    """A command that prints and whose compiled code writes to file descriptor 1 keeps stdout
    clean under --json."""
    def noisy(args):
        print("a log line")
        os.write(1, b"compiled code on fd 1\n")
        emit_json(args, {"ok": True})
        return 0
    monkeypatch.setattr(conicity_command, "cmd_conicity", noisy)
    assert main(["conicity", "--amplitude", "0.003", "--json"]) == 0
    out = capfd.readouterr()
    assert json.loads(out.out) == {"ok": True}
    assert "a log line" in out.err and "compiled code on fd 1" in out.err


def test_without_json_stdout_keeps_the_text(capfd):
    assert main(["conicity", "--amplitude", "0.003"]) == 0
    out = capfd.readouterr()
    assert "equivalent conicity" in out.out

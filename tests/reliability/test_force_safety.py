"""``--force`` never deletes or overwrites what granmix did not write (the third reliability pass).

Each command that writes a folder is pointed, with and without ``--force``, at folders it must not
touch: a repository-like tree, a home-like folder with a private key, a copy of ``docs/``, the
installed package, and a symbolic link to a user's folder. Each case must exit 2 with one line
that names the path, and leave every file as it was (a snapshot of names, bytes and modes).
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from granmix._atomic import MARKER, package_folder
from granmix.cli import main
from tests.reliability.probe import WPD

ROOT = Path(__file__).resolve().parents[2]


def _snapshot(folder: Path) -> dict:
    return {
        str(p.relative_to(folder)): (p.read_bytes() if p.is_file() else None, p.stat().st_mode)
        for p in sorted(folder.rglob("*"))
        if not p.is_symlink()
    }


@pytest.fixture
def targets(tmp_path) -> dict[str, Path]:
    repo = tmp_path / "repo"
    (repo / ".git").mkdir(parents=True)
    (repo / "README.md").write_text("# my project\n")
    (repo / "campaigns").mkdir()
    (repo / "campaigns" / "plan.json").write_text("{}")
    home = tmp_path / "home"
    (home / ".ssh").mkdir(parents=True)
    (home / ".ssh" / "id_ed25519").write_text("PRIVATE KEY\n")
    (home / "thesis.tex").write_text("\\chapter{}\n")
    docs = tmp_path / "docs"
    shutil.copytree(ROOT / "docs", docs)
    user = tmp_path / "user-folder"
    user.mkdir()
    (user / "data.csv").write_text("a,b\n1,2\n")
    link = tmp_path / "link"
    link.symlink_to(user)
    return {"repository": repo, "home": home, "docs": docs, "symlink": link}


def _commands(out: Path, tmp_path: Path) -> dict[str, list[str]]:
    wpd = tmp_path / "p.json"
    wpd.write_text(json.dumps(WPD))
    return {
        "calibrate": ["calibrate", "--out", str(out), "--no-sampling"],
        "compare": ["compare", "--out", str(out)],
        "report": ["report", str(tmp_path / "no-results"), "--out", str(out)],
        "import-wpd": [
            "data",
            "import-wpd",
            str(wpd),
            "--id",
            out.name,
            "--x",
            "shear_rate_star",
            "--y",
            "tau_star",
            "--out",
            str(out.parent),
        ],
    }


@pytest.mark.parametrize("force", [False, True], ids=["plain", "force"])
@pytest.mark.parametrize("command", ["calibrate", "compare", "report", "import-wpd"])
@pytest.mark.parametrize("target", ["repository", "home", "docs", "symlink"])
def test_a_folder_granmix_did_not_write_is_left_untouched_with_or_without_force(
    targets, tmp_path, capsys, command, target, force
):
    out = targets[target]
    watched = out.resolve()
    before = _snapshot(watched)
    argv = _commands(out, tmp_path)[command] + (["--force"] if force else [])
    code = main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2, (argv, err)
    assert len(err) == 1 and "Traceback" not in err[0], err
    assert str(out) in err[0] or str(watched) in err[0], err[0]  # names the path it refused
    assert _snapshot(watched) == before
    assert out.is_symlink() == (target == "symlink")


@pytest.mark.parametrize("force", [False, True], ids=["plain", "force"])
def test_no_command_writes_into_the_installed_package(tmp_path, capsys, force):
    pkg = package_folder()
    before = {str(p.relative_to(pkg)) for p in pkg.rglob("*") if "__pycache__" not in p.parts}
    for argv in (
        ["calibrate", "--out", str(pkg), "--no-sampling"],
        ["calibrate", "--out", str(pkg / "fitting"), "--no-sampling"],
        ["compare", "--out", str(pkg / "data" / "datasets")],
    ):
        code = main(argv + (["--force"] if force else []))
        err = capsys.readouterr().err.strip().splitlines()
        assert code == 2 and len(err) == 1 and "installed package" in err[0], (argv, err)
    after = {str(p.relative_to(pkg)) for p in pkg.rglob("*") if "__pycache__" not in p.parts}
    assert after == before


def test_force_replaces_granmix_files_and_keeps_the_users_files_beside_them(tmp_path, capsys):
    wpd = tmp_path / "p.json"
    wpd.write_text(json.dumps(WPD))
    argv = ["data", "import-wpd", str(wpd), "--id", "mine", "--x", "shear_rate_star", "--y", "tau_star"]
    argv += ["--out", str(tmp_path / "out")]
    assert main(argv) == 0
    folder = tmp_path / "out" / "mine"
    manifest = json.loads((folder / MARKER).read_text())["files"]
    (folder / "my_notes.txt").write_text("what I saw")
    assert main(argv) == 2  # without --force: refused, naming the file
    assert "my_notes.txt" in capsys.readouterr().err
    assert main(argv + ["--force"]) == 0
    assert (folder / "my_notes.txt").read_text() == "what I saw"
    assert json.loads((folder / MARKER).read_text())["files"] == manifest  # the note is still not granmix's
    assert main(argv) == 2  # and so still refused without --force


def test_an_empty_folder_is_a_valid_output(tmp_path):
    out = tmp_path / "empty"
    out.mkdir()
    wpd = tmp_path / "p.json"
    wpd.write_text(json.dumps(WPD))
    (out / "x").mkdir()
    argv = ["data", "import-wpd", str(wpd), "--id", "x", "--x", "shear_rate_star", "--y", "tau_star"]
    assert main(argv + ["--out", str(out)]) == 0
    assert (out / "x" / MARKER).is_file()

"""gantry.io.results: atomic writers, result paths inside the root, stray temporaries, file modes."""

from __future__ import annotations

import os
import stat
import subprocess
import sys

import pytest

from gantry.errors import ConfigError
from gantry.io.results import clean_stray_temporaries, inside, make_temp_dir, umask, write_json


@pytest.mark.parametrize("part", [".", "..", "a/b", "", "../x", "/abs", ".hidden", "a b", "x" * 256])
def test_inside_refuses_unsafe_components(tmp_path, part):
    with pytest.raises(ConfigError, match="not a safe file or folder name"):
        inside(tmp_path, part)


def test_inside_refuses_a_link_out_of_the_root(tmp_path):
    (tmp_path / "root").mkdir()
    (tmp_path / "elsewhere").mkdir()
    (tmp_path / "root" / "exp").symlink_to(tmp_path / "elsewhere")
    with pytest.raises(ConfigError, match="outside the results root"):
        inside(tmp_path / "root", "exp")
    assert inside(tmp_path / "root", "ok", "LTI-500mm-smooth-0.2.json") == tmp_path / "root" / "ok" / \
        "LTI-500mm-smooth-0.2.json"


def _dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_clean_stray_temporaries_removes_only_those_of_dead_processes(tmp_path):
    dead = _dead_pid()
    (tmp_path / "sub").mkdir()
    stray_file = tmp_path / "sub" / f".tables.json.gantry-tmp-{dead}-abc"
    stray_file.write_text("{")
    stray_dir = tmp_path / f".LTI-0123.gantry-tmp-{dead}-def"
    stray_dir.mkdir()
    mine = tmp_path / f".x.json.gantry-tmp-{os.getpid()}-ghi"
    mine.write_text("")
    kept = [tmp_path / "tables.json", tmp_path / ".hidden", tmp_path / f".y.tmp-{dead}"]
    for k in kept:
        k.write_text("")
    removed = clean_stray_temporaries(tmp_path)
    assert set(removed) == {stray_file, stray_dir}
    assert not stray_file.exists() and not stray_dir.exists() and mine.exists()
    assert all(k.exists() for k in kept)


@pytest.mark.parametrize("mask", [0o022, 0o027, 0o077])
def test_files_and_folders_respect_the_umask(tmp_path, mask):
    old = os.umask(mask)
    try:
        assert umask() == mask
        f = write_json(tmp_path / "new" / "r.json", {"a": 1})
        d = make_temp_dir(tmp_path, "design")
    finally:
        os.umask(old)
    assert stat.S_IMODE(f.stat().st_mode) == 0o666 & ~mask
    assert stat.S_IMODE(d.stat().st_mode) == 0o777 & ~mask
    assert stat.S_IMODE((tmp_path / "new").stat().st_mode) == 0o777 & ~mask
    assert [p.name for p in f.parent.iterdir()] == ["r.json"]   # no temporary left behind

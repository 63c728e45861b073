"""Files a run publishes appear whole or not at all; a failure to write is one error naming the file."""

import errno

import pytest

from dockbot.errors import DockbotError
from dockbot.outputs import partial_path, published_text, write_bytes, write_json


def test_a_file_appears_under_its_name_only_when_complete(tmp_path):
    path = tmp_path / "rows.csv"
    with published_text(path) as handle:
        handle.write("a,b\n")
        assert not path.exists() and partial_path(path).is_file()  # written under its temporary name
    assert path.read_text() == "a,b\n" and not partial_path(path).exists()
    assert partial_path(tmp_path / "movie.mp4").name == ".movie.partial.mp4"  # OpenCV picks codecs by suffix


def test_an_error_half_way_leaves_the_file_that_was_there(tmp_path):
    path = tmp_path / "summary.json"
    write_json(path, {"episodes": 2})
    with pytest.raises(RuntimeError, match="boom"), published_text(path) as handle:
        handle.write('{"episodes": 3')
        raise RuntimeError("boom")
    assert path.read_text() == '{\n  "episodes": 2\n}\n' and not partial_path(path).exists()


def test_a_full_disk_is_one_error_naming_the_file(tmp_path, monkeypatch):
    import os

    def full(descriptor):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "fsync", full)
    with pytest.raises(DockbotError, match=r"could not write .*image.png: No space left on device"):
        write_bytes(tmp_path / "image.png", b"\x89PNG")
    assert list(tmp_path.iterdir()) == []

import os

import pytest
import torch

from dockbot.checkpoint import load_checkpoint, newest_checkpoint, save_checkpoint
from dockbot.errors import DockbotError


def test_roundtrip_and_atomic_write(tmp_path):
    path = save_checkpoint(tmp_path / "c" / "last.pt", "rl", {"seed": 1}, {"w": torch.arange(3)})
    assert sorted(p.name for p in path.parent.iterdir()) == ["last.pt"]  # no temporary file left behind
    payload = load_checkpoint(path, "rl")
    assert payload["config"] == {"seed": 1} and torch.equal(payload["state"]["w"], torch.arange(3))


def test_missing_checkpoint(tmp_path):
    with pytest.raises(DockbotError, match="checkpoint not found"):
        load_checkpoint(tmp_path / "nope.pt", "rl")


def test_corrupt_checkpoint(tmp_path):
    path = tmp_path / "bad.pt"
    path.write_bytes(b"this is not a checkpoint")
    with pytest.raises(DockbotError, match="corrupt"):
        load_checkpoint(path, "rl")


def test_truncated_checkpoint(tmp_path):
    path = save_checkpoint(tmp_path / "last.pt", "rl", {}, {"w": torch.zeros(1000)})
    path.write_bytes(path.read_bytes()[:500])
    with pytest.raises(DockbotError, match="corrupt"):
        load_checkpoint(path, "rl")


def test_foreign_and_other_phase_checkpoints(tmp_path):
    torch.save({"weights": torch.zeros(2)}, tmp_path / "foreign.pt")
    with pytest.raises(DockbotError, match="not a dockbot checkpoint"):
        load_checkpoint(tmp_path / "foreign.pt", "rl")
    save_checkpoint(tmp_path / "vision.pt", "vision", {}, {})
    with pytest.raises(DockbotError, match="phase 'vision', expected phase 'rl'"):
        load_checkpoint(tmp_path / "vision.pt", "rl")


def test_newest_checkpoint_skips_other_phases(tmp_path):
    import os

    older = save_checkpoint(tmp_path / "a" / "checkpoints" / "last.pt", "rl", {}, {})
    newer = save_checkpoint(tmp_path / "b" / "checkpoints" / "last.pt", "vision", {}, {})
    os.utime(older, (1, 1))
    assert newer.stat().st_mtime > older.stat().st_mtime
    assert newest_checkpoint(tmp_path, "rl") == older
    with pytest.raises(DockbotError, match="no where checkpoint"):
        newest_checkpoint(tmp_path, "where")


def test_checkpoint_has_ordinary_file_permissions(tmp_path):
    import os
    import stat

    umask = os.umask(0o022)
    try:
        path = save_checkpoint(tmp_path / "last.pt", "rl", {}, {})
    finally:
        os.umask(umask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o644


def test_a_save_that_cannot_be_written_is_a_clear_error_and_keeps_the_old_file(tmp_path, monkeypatch):
    blocked = tmp_path / "a_file"
    blocked.write_text("not a folder")
    with pytest.raises(DockbotError, match=r"could not write the checkpoint .*a_file/last\.pt: "):
        save_checkpoint(blocked / "last.pt", "rl", {}, {})
    good = save_checkpoint(tmp_path / "last.pt", "rl", {"seed": 1}, {})

    def disk_full(payload, handle):
        handle.write(b"partial")
        raise RuntimeError("[enforce fail at inline_container.cc:664] . unexpected pos 4736 vs 4630")

    monkeypatch.setattr("dockbot.checkpoint.torch.save", disk_full)
    with pytest.raises(DockbotError, match=r"could not write the checkpoint .*last\.pt: \[enforce fail"):
        save_checkpoint(good, "rl", {"seed": 2}, {})
    monkeypatch.undo()
    assert load_checkpoint(good, "rl")["config"] == {"seed": 1}  # the previous checkpoint survives whole
    assert [p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")] == []


class _Payload:
    """A pickle that would run code when unpickled without weights_only."""

    def __reduce__(self):
        return (print, ("this ran",))


def test_a_pickle_with_code_is_refused_without_advising_to_load_it_unsafely(tmp_path):
    path = tmp_path / "evil.pt"
    torch.save({"format": "dockbot-checkpoint", "x": _Payload()}, path)
    with pytest.raises(DockbotError) as error:
        load_checkpoint(path, "rl")
    message = str(error.value)
    assert "is not a dockbot checkpoint, or it is corrupt" in message and "does not load it" in message
    assert "weights_only=False" not in message and "arbitrary code" not in message


def test_non_finite_weights_are_refused(tmp_path):
    def state(weight):
        return {"learner": {"network": {"weight": torch.tensor(weight)}}}

    path = save_checkpoint(tmp_path / "last.pt", "rl", {}, state([1.0, 0.0]))
    assert load_checkpoint(path, "rl")
    save_checkpoint(path, "rl", {}, state([1.0, float("nan")]))
    with pytest.raises(DockbotError, match=r"not finite \(nan or inf\) in state\.learner\.network\.weight"):
        load_checkpoint(path, "rl")


def test_the_newest_run_search_says_which_runs_it_skipped(tmp_path, capsys):
    good = save_checkpoint(tmp_path / "old" / "checkpoints" / "last.pt", "rl", {}, {})
    other = save_checkpoint(tmp_path / "vision" / "checkpoints" / "last.pt", "vision", {}, {})
    broken = tmp_path / "new" / "checkpoints" / "last.pt"
    broken.parent.mkdir(parents=True)
    broken.write_bytes(b"torn")
    for age, path in ((300, good), (200, other), (100, broken)):
        os.utime(path, (os.path.getmtime(path) - age, os.path.getmtime(path) - age))
    os.utime(broken, None)  # the newest
    assert newest_checkpoint(tmp_path, "rl") == good
    err = capsys.readouterr().err
    assert f"warning: skipped {broken}" in err and "vision" not in err  # another phase's run is no warning


def test_a_checkpoint_whose_config_is_no_mapping_or_lacks_its_sections_is_one_clear_error(tmp_path):
    from dockbot.checkpoint import FORMAT, VERSION
    from dockbot.runtime.policy import load_rl_model

    torch.save({"format": FORMAT, "version": VERSION, "phase": "rl", "config": "abc", "state": {}}, tmp_path / "s.pt")
    with pytest.raises(DockbotError, match="its config is a str, not a mapping"):
        load_checkpoint(tmp_path / "s.pt", "rl")
    save_checkpoint(tmp_path / "no_rl.pt", "rl", {"world": {}}, {})
    with pytest.raises(DockbotError, match=r"its config lacks the section\(s\) \['rl'\]"):
        load_rl_model(tmp_path / "no_rl.pt")

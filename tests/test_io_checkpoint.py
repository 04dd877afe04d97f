"""Checkpoints: bit-exact round trip, atomicity, self-description, schedule."""

from __future__ import annotations

import os

import numpy as np
import pytest

from monolayer import __version__
from monolayer.io.checkpoint import (
    FORMAT_VERSION,
    CheckpointError,
    CheckpointSchedule,
    atomic_write,
    load_checkpoint,
    save_checkpoint,
)


def _state(rng: np.random.Generator) -> dict:
    return {
        "t": 0.1 + 0.2,  # not exactly representable: must survive bit for bit
        "dt": float(np.nextafter(1e-3, 1.0)),
        "n_steps": 12345678901,
        "done": False,
        "stepper": "rk45",
        "nothing": None,
        "edge": rng.standard_normal((57, 2)),
        "f": rng.standard_normal(40) * 1e-300,  # subnormals
        "ints": np.arange(7, dtype=np.int32),
        "empty": np.zeros((0, 2)),
        "history": {"f_prev": rng.standard_normal(40), "err_prev": 0.37, "steps": [1, 2.5, "x"]},
        "pair": (1, np.float32(2.5)),
    }


def test_round_trip_is_bit_exact(tmp_path, rng):
    state = _state(rng)
    path = save_checkpoint(tmp_path / "ckpt.npz", state, metadata={"config": "sim.toml"})
    back, meta = load_checkpoint(path, with_metadata=True)
    assert set(back) == set(state)
    for key in ("t", "dt", "n_steps", "done", "stepper", "nothing"):
        assert back[key] == state[key] and type(back[key]) is type(state[key])
    assert back["t"].hex() == state["t"].hex()
    for key in ("edge", "f", "ints", "empty"):
        assert back[key].dtype == state[key].dtype and back[key].shape == state[key].shape
        assert back[key].tobytes() == state[key].tobytes()
    assert back["history"]["err_prev"] == 0.37
    assert back["history"]["f_prev"].tobytes() == state["history"]["f_prev"].tobytes()
    assert back["history"]["steps"] == [1, 2.5, "x"]
    assert isinstance(back["pair"], tuple) and back["pair"][1] == np.float32(2.5)
    assert back["pair"][1].dtype == np.float32
    assert meta["format_version"] == FORMAT_VERSION
    assert meta["monolayer_version"] == __version__
    assert meta["metadata"] == {"config": "sim.toml"}


def test_unsupported_entries_are_refused(tmp_path):
    with pytest.raises(CheckpointError, match="unsupported type"):
        save_checkpoint(tmp_path / "c.npz", {"obj": object()})
    with pytest.raises(CheckpointError, match="object array"):
        save_checkpoint(tmp_path / "c.npz", {"obj": np.array([1, "a", None], dtype=object)})
    assert not (tmp_path / "c.npz").exists()


def test_failed_write_keeps_the_good_checkpoint(tmp_path, rng):
    path = tmp_path / "ckpt.npz"
    save_checkpoint(path, {"t": 1.0, "edge": rng.standard_normal((5, 2))})
    good = path.read_bytes()

    def crash(fh):
        fh.write(b"PK\x03\x04 partial zip")  # a partial file, then the process "dies"
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        atomic_write(path, crash)
    assert path.read_bytes() == good
    assert [p.name for p in tmp_path.iterdir()] == ["ckpt.npz"]  # temp file removed
    assert load_checkpoint(path)["t"] == 1.0


def test_leftover_temp_file_from_a_killed_writer_is_ignored(tmp_path):
    path = tmp_path / "ckpt.npz"
    save_checkpoint(path, {"t": 2.0})
    # what SIGKILL during a write leaves behind: a truncated temp file next to the good one
    (tmp_path / ".ckpt.npz.abc123.tmp").write_bytes(b"PK\x03\x04trunc")
    assert load_checkpoint(path)["t"] == 2.0
    save_checkpoint(path, {"t": 3.0})
    assert load_checkpoint(path)["t"] == 3.0


def test_replace_is_atomic_rename(tmp_path, monkeypatch):
    """The final file only ever appears through os.replace of a complete temp file."""
    path = tmp_path / "ckpt.npz"
    seen = []
    real = os.replace

    def spy(src, dst):
        seen.append(load_checkpoint(src)["t"])  # the temp file is already complete
        real(src, dst)

    monkeypatch.setattr(os, "replace", spy)
    save_checkpoint(path, {"t": 4.0})
    assert seen == [4.0]


@pytest.mark.parametrize(
    ("content", "match"),
    [(None, "no checkpoint"), (b"", "unreadable"), (b"PK\x03\x04junk", "unreadable")],
)
def test_bad_files_give_specific_errors(tmp_path, content, match):
    path = tmp_path / "ckpt.npz"
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(CheckpointError, match=match):
        load_checkpoint(path)


def test_truncated_checkpoint_is_detected(tmp_path, rng):
    path = save_checkpoint(tmp_path / "ckpt.npz", {"edge": rng.standard_normal((200, 2))})
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(CheckpointError, match="unreadable"):
        load_checkpoint(path)


def test_foreign_npz_and_newer_format(tmp_path):
    np.savez(tmp_path / "other.npz", a=np.ones(3))
    with pytest.raises(CheckpointError, match="not a monolayer checkpoint"):
        load_checkpoint(tmp_path / "other.npz")
    path = save_checkpoint(tmp_path / "c.npz", {"t": 1.0})
    import json

    with np.load(path) as data:
        arrays = dict(data)
    meta = json.loads(str(arrays["__meta__"]))
    meta["format_version"] = FORMAT_VERSION + 1
    arrays["__meta__"] = np.array(json.dumps(meta))
    np.savez(path, **arrays)
    with pytest.raises(CheckpointError, match="newer"):
        load_checkpoint(path)


class _Clock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


class _Sim:
    n_steps = 0


def test_schedule_steps_or_wall_time():
    clock = _Clock()
    sched = CheckpointSchedule(every_steps=5, every_seconds=10.0, clock=clock)
    sim = _Sim()
    fired = []
    for step in range(1, 21):
        sim.n_steps = step
        clock.now += 1.0 if step != 7 else 20.0  # a slow step 7
        if sched(sim):
            fired.append(step)
    # 5 by count, 7 by wall time (20 s), 10 and 15 and 20 by count (wall reset at each mark)
    assert fired == [5, 7, 10, 15, 20]
    sim.n_steps = 20
    assert not sched(sim)  # never twice for the same step


def test_schedule_validation():
    with pytest.raises(ValueError):
        CheckpointSchedule(every_steps=0)
    with pytest.raises(ValueError):
        CheckpointSchedule(every_seconds=-1.0)
    sched = CheckpointSchedule()
    assert not sched.due(100)

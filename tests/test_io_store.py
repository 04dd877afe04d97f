"""Hash-keyed result directories: paths, atomic writes, lenient reads, stable keys."""

from __future__ import annotations

import hashlib
import json

import pytest

from monolayer.io.store import HashStore, content_key
from monolayer.sweep.store import job_key


def test_content_key_is_canonical_json_sha256():
    payload = {"kind": "k", "inputs": {"b": 1, "a": [1.5, "x"]}, "version": "0.1.0"}
    text = json.dumps(payload, sort_keys=True, separators=(",", ":"))
    assert content_key(payload) == hashlib.sha256(text.encode()).hexdigest()[:24]
    assert content_key(dict(reversed(payload.items()))) == content_key(payload)
    assert len(content_key(payload, 40)) == 40
    # the sweep's job keys (and so existing job directories) are these digests
    inputs = {"Lambda": 8.0, "beta": 0.5}
    assert job_key("alpha_c", inputs, "0.1.0") == content_key(
        {"kind": "alpha_c", "inputs": inputs, "version": "0.1.0"}
    )


def test_layout_with_and_without_fanout(tmp_path):
    flat = HashStore(tmp_path, ".nc")
    fan = HashStore(tmp_path / "jobs", ".json", fanout=2)
    assert flat.path("abc123") == tmp_path / "abc123.nc"
    assert fan.path("abc123") == tmp_path / "jobs" / "ab" / "abc123.json"
    for bad in ("", "../x", ".hidden"):
        with pytest.raises(ValueError):
            fan.path(bad)


def test_write_read_and_damaged_entries(tmp_path):
    store = HashStore(tmp_path, ".json", fanout=2)
    assert store.read_json("ab12") is None and "ab12" not in store
    path = store.write_json("ab12", {"key": "ab12", "x": 1.5})
    assert "ab12" in store and store.read_json("ab12") == {"key": "ab12", "x": 1.5}
    assert path.read_text().endswith("\n")
    store.write_json("cd34", {"key": "cd34"})
    assert list(store.keys()) == ["ab12", "cd34"]
    path.write_text("{ truncated")
    assert store.read_json("ab12") is None  # damaged: treated as absent

    def fail(tmp):
        tmp.write_text("half")
        raise KeyboardInterrupt

    store.write_json("ab12", {"key": "ab12"})
    with pytest.raises(KeyboardInterrupt):
        store.write("ab12", fail)
    assert store.read_json("ab12") == {"key": "ab12"}
    assert sorted(p.name for p in path.parent.iterdir()) == ["ab12.json"]
    assert store.read("ab12", lambda p: 1 / 0) is None  # a loader may reject an entry

"""Every sweep-cache record carries its own sha256: an edited record is recomputed and reported.

Two cheap points (the sphere at rtol 1e-3, ~0.3 s each). The edit changes one digit of D
and leaves valid JSON, which the store used to trust and copy into the table.
"""

import json

import pytest

from dragkit.cli import main
from dragkit.tables import build_table, load_spec
from dragkit.tables.store import CACHE_DIR, ResultStore, record_digest

SPEC = """\
name = "tiny"
dim = 3
rtol = 1e-3
[family]
kind = "list"
bodies = [{ xi = 0.0, kind = "sphere" }]
[grid]
h = [0.1, 0.2]
"""


def _edit_one_digit(path):
    record = json.loads(path.read_text())
    text = repr(record["result"]["D"])
    digit = next(i for i, ch in enumerate(text) if ch.isdigit() and ch not in "0")
    edited = text[:digit] + str((int(text[digit]) + 1) % 10) + text[digit + 1:]
    record["result"]["D"] = float(edited)
    path.write_text(json.dumps(record, indent=2, sort_keys=True))  # still valid JSON
    return float(text), float(edited)


def test_an_edited_cache_record_is_recomputed_and_reported(tmp_path, capsys):
    spec_path = tmp_path / "tiny.toml"
    spec_path.write_text(SPEC)
    out = tmp_path / "out"
    clean = build_table(load_spec(spec_path), out)
    clean_bytes = clean.csv_path.read_bytes()
    cache = out / CACHE_DIR
    record_path = sorted(p for p in cache.glob("*.json") if not p.name.startswith("."))[0]
    stored = json.loads(record_path.read_text())
    assert stored["sha256"] == record_digest(stored)  # every record carries its digest
    before, after = _edit_one_digit(record_path)
    assert before != after
    assert ResultStore(cache).get(record_path.stem) is None  # not trusted
    code = main(["table", str(spec_path), "--out", str(out), "-q"])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    assert "1 cache entries failed their integrity check" in captured.err
    assert record_path.name in captured.err
    assert "(1 computed, 1 of them damaged entries, 1 reused" in captured.out
    # the recomputed point is the clean one (seconds aside) and the record is whole again
    rows = [line.split(",") for line in clean.csv_path.read_text().splitlines()]
    clean_rows = [line.split(",") for line in clean_bytes.decode().splitlines()]
    seconds = rows[0].index("seconds")
    assert [r[:seconds] + r[seconds + 1:] for r in rows] == \
        [r[:seconds] + r[seconds + 1:] for r in clean_rows]
    assert ResultStore(cache).get(record_path.stem)["result"]["D"] == before
    meta = json.loads(clean.json_path.read_text())
    assert meta["sweep"]["damaged"] == [record_path.name]


def test_damaged_registry_and_cache_records(tmp_path):
    # a registry or a cached point that is not UTF-8 was an internal error (UnicodeDecodeError)
    from dragkit.errors import TableError
    from dragkit.tables.registry import read_registry

    registry = tmp_path / "registry.txt"
    registry.write_bytes(bytes(range(256)))
    with pytest.raises(TableError, match="not UTF-8 text"):
        read_registry(registry)
    store = ResultStore(tmp_path / "cache")
    store.directory.mkdir(parents=True, exist_ok=True)
    store.path("abc").write_bytes(bytes(range(256)))
    assert store.get("abc") is None and "abc" in store.damaged  # recomputed, not a crash

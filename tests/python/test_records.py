"""Episode records from Python (DESIGN §2 "Episode record"): env.record() in the
JSON-lines format, areq.save_records / areq.load_records round trips that the C++ tools read
and write, and malformed files rejected with the file and the line."""

import json
import subprocess

import pytest

import areq

RECORD_KEYS = {"seed", "rows", "cols", "grid", "agents", "goals", "steps", "terminated", "fov"}
STEP_KEYS = {"actions", "agents", "collected", "collisions", "reward"}


def play(env, steps):
    env.reset()
    for t in range(steps):
        env.step({a: (t + i) % 5 for i, a in enumerate(env.agents)})
    return env.record()


def test_record_has_the_design_format():
    env = areq.GapEnv("default", seed=3)
    rec = play(env, 6)
    assert set(rec) == RECORD_KEYS
    assert rec["rows"] == len(rec["grid"]) == 23 and rec["cols"] == len(rec["grid"][0]) == 23
    assert set("".join(rec["grid"])) <= {"#", "."}
    assert rec["seed"] == env.episode_seed == areq.derive_seed(3, 0, 0)
    assert len(rec["agents"]) == 4 and len(rec["goals"]) == 10 and len(rec["steps"]) == 6
    for t, step in enumerate(rec["steps"]):
        assert set(step) == STEP_KEYS
        assert step["actions"] == [(t + i) % 5 for i in range(4)]
    assert [list(c) for c in env._core.agent_cells] == rec["steps"][-1]["agents"]
    assert rec["terminated"] is False
    assert rec["fov"] == 11


def test_save_then_load_round_trip(tmp_path, areq_bin):
    env = areq.GapEnv("small", seed=1)
    records = [play(env, 5), play(env, 50)]
    path = tmp_path / "episodes.jsonl"
    areq.save_records(path, records)
    assert not (tmp_path / "episodes.jsonl.tmp").exists()
    assert areq.load_records(path) == records
    # The file is plain JSON lines, one record per line.
    with open(path) as f:
        assert [json.loads(line) for line in f] == records


def test_load_records_reads_the_cpp_tools_files(tmp_path, areq_bin):
    path = tmp_path / "rollout.jsonl"
    subprocess.run([areq_bin, "rollout", "--episodes", "3", "--seed", "2", "--out", str(path)],
                   check=True, capture_output=True)
    records = areq.load_records(str(path))
    assert len(records) == 3
    with open(path) as f:
        assert records == [json.loads(line) for line in f]


def test_malformed_records_name_the_file_and_line(tmp_path):
    good = json.dumps(play(areq.GapEnv("default"), 2))
    path = tmp_path / "bad.jsonl"
    path.write_text(good + "\n" + '{"seed": 1}\n')
    with pytest.raises(ValueError, match=rf"{path}:2: not a valid episode record: "
                                         r".*missing key 'grid'"):
        areq.load_records(path)
    with pytest.raises(ValueError, match=r"cannot open episode file '.*nothing.jsonl'"):
        areq.load_records(tmp_path / "nothing.jsonl")
    bad = json.loads(good)
    bad["grid"][3] = bad["grid"][3][:-1]
    with pytest.raises(ValueError, match=r"record 1: not a valid episode record"):
        areq.save_records(tmp_path / "out.jsonl", [json.loads(good), bad])
    assert not (tmp_path / "out.jsonl").exists()


def test_binary_garbage_is_a_readable_error(tmp_path):
    path = tmp_path / "garbage.jsonl"
    path.write_bytes(bytes(range(256)) * 8)
    with pytest.raises(ValueError) as e:
        areq.load_records(path)
    message = str(e.value)
    assert f"{path}:1: not a valid episode record" in message
    assert message.isascii() and message.isprintable(), message

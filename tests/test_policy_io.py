import zipfile

import numpy as np
import pytest

from ucql.agent import initial_q_function
from ucql.errors import PolicyFileError
from ucql.policy_io import load_policy, save_policy


def test_policy_file_round_trips_q_temperatures_counts_and_metadata(tmp_path):
    rng = np.random.default_rng(3)
    q = rng.normal(size=(49, 10))
    temps = rng.uniform(0.01, 1.0, size=49)
    counts = rng.integers(0, 500, size=49)
    save_policy(tmp_path / "p.npz", q, temps, counts, {"seed": 3, "scenario": "paper_lobby"})
    policy = load_policy(tmp_path / "p.npz")
    np.testing.assert_array_equal(policy.q, q)
    np.testing.assert_array_equal(policy.temperatures, temps)
    np.testing.assert_array_equal(policy.update_counts, counts)
    assert policy.metadata["seed"] == 3 and policy.metadata["scenario"] == "paper_lobby"
    assert policy.metadata["format"] == "ucql-policy" and "ucql_version" in policy.metadata


def test_policy_file_holds_no_pickled_objects(tmp_path):
    save_policy(tmp_path / "p.npz", initial_q_function())
    with np.load(tmp_path / "p.npz", allow_pickle=False) as npz:
        assert all(npz[name].dtype != object for name in npz.files)


def test_writing_is_atomic_and_leaves_no_temporary_files(tmp_path):
    save_policy(tmp_path / "p.npz", initial_q_function())
    save_policy(tmp_path / "p.npz", initial_q_function() + 1)
    assert [p.name for p in tmp_path.iterdir()] == ["p.npz"]
    assert load_policy(tmp_path / "p.npz").q[0, 0] == 1.0


def test_a_truncated_file_is_rejected_with_a_clear_error(tmp_path):
    save_policy(tmp_path / "p.npz", initial_q_function())
    data = (tmp_path / "p.npz").read_bytes()
    (tmp_path / "t.npz").write_bytes(data[: len(data) // 2])
    with pytest.raises(PolicyFileError, match="unreadable policy file"):
        load_policy(tmp_path / "t.npz")


def test_a_foreign_npz_is_rejected(tmp_path):
    np.savez(tmp_path / "f.npz", weights=np.zeros(3))
    with pytest.raises(PolicyFileError, match="not a UCQL policy file"):
        load_policy(tmp_path / "f.npz")


def test_a_pickled_object_array_is_refused(tmp_path):
    np.savez(
        tmp_path / "p.npz",
        q=np.array([object()], dtype=object),
        temperatures=np.ones(49),
        update_counts=np.zeros(49),
        metadata_json=np.array("{}"),
    )
    with pytest.raises(PolicyFileError):
        load_policy(tmp_path / "p.npz")


def test_wrong_shapes_and_non_finite_values_are_rejected(tmp_path):
    with zipfile.ZipFile(tmp_path / "x.npz", "w"):
        pass
    with pytest.raises(PolicyFileError):
        load_policy(tmp_path / "x.npz")
    q = initial_q_function()
    q[3, 3] = np.nan
    save_path = tmp_path / "nan.npz"
    np.savez(
        save_path,
        q=q,
        temperatures=np.ones(49),
        update_counts=np.zeros(49, np.int64),
        metadata_json=np.array('{"format": "ucql-policy", "format_version": 1}'),
    )
    with pytest.raises(PolicyFileError, match="non-finite"):
        load_policy(save_path)
    with pytest.raises(PolicyFileError, match="shape"):
        save_policy(tmp_path / "bad.npz", np.zeros((10, 49)))


def test_a_missing_file_is_reported_by_name(tmp_path):
    with pytest.raises(PolicyFileError, match="not found"):
        load_policy(tmp_path / "nope.npz")

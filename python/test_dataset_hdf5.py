"""Tests of dataset_hdf5: round trip, import of a robomimic-layout file with other key names,
and every kind of bad input failing with a message that names the demo and the key."""

import json
import os
from pathlib import Path

import h5py
import numpy as np
import pytest

import dataset_hdf5 as ds
from mujoco_sim import free_bodies

SCENE = str(Path(__file__).resolve().parent.parent / "studies" / "scenes" / "block_reach.xml")
# As the Rust side asks: the objects' state at any width (None).
OURS = {"ee_position": ("robot0_eef_pos", 3), "gripper_opening": ("robot0_gripper_qpos", 1),
        "objects": ("object", None)}
ACTIONS = ("actions", 4)
MASKS = free_bodies(SCENE)  # one target per scene object
FIRST, SECOND = MASKS


def demo(steps: int, seed: int, target: str) -> dict:
    rng = np.random.default_rng(seed)
    return {"obs": {"robot0_eef_pos": rng.normal(size=(steps, 3)),
                    "robot0_gripper_qpos": rng.uniform(0, 0.08, (steps, 1)),
                    "object": rng.normal(size=(steps, 6))},
            "actions": rng.normal(size=(steps, 4)),
            "attrs": {"target": target, "mode": "wide"}}


def write(path, demos, masks=None):
    ds.write_dataset(str(path), demos, json.dumps({"env_name": "block_reach"}),
                     masks if masks is not None else {FIRST: [0], SECOND: [1]})


def read(path, **overrides):
    arguments = dict(obs_keys=OURS, actions=ACTIONS, target_attribute="target",
                     target_masks=MASKS)
    arguments.update(overrides)
    return ds.read_dataset(str(path), **arguments)


def test_round_trip_is_exact_and_has_robomimics_layout(tmp_path):
    path = tmp_path / "dataset.hdf5"
    demos = [demo(5, 0, FIRST), demo(7, 1, SECOND)]
    write(path, demos)
    with h5py.File(path) as file:
        assert file["data"].attrs["total"] == 12
        assert json.loads(file["data"].attrs["env_args"]) == {"env_name": "block_reach"}
        assert file["data/demo_1"].attrs["num_samples"] == 7
        assert file["data/demo_1/obs/object"].shape == (7, 6)
        assert list(file[f"mask/{SECOND}"][()]) == [b"demo_1"]
    back, env_args = read(path)
    assert json.loads(env_args) == {"env_name": "block_reach"}
    assert [d["name"] for d in back] == ["demo_0", "demo_1"]
    for original, copy in zip(demos, back):
        assert copy["target"] == original["attrs"]["target"] and copy["mode"] == "wide"
        np.testing.assert_array_equal(copy["actions"], original["actions"])
        for ours, (key, _) in OURS.items():
            np.testing.assert_array_equal(copy["obs"][ours], original["obs"][key])
    assert os.listdir(tmp_path) == ["dataset.hdf5"]


def test_a_foreign_file_is_read_through_a_key_mapping(tmp_path):
    # As robomimic's tools write it: other obs names, no target attribute, targets in masks,
    # demo_10 after demo_2, extra keys ignored.
    path = tmp_path / "recorded.hdf5"
    rng = np.random.default_rng(3)
    with h5py.File(path, "w") as file:
        for index, steps in [(10, 4), (2, 3)]:
            group = file.create_group(f"data/demo_{index}")
            group.attrs["num_samples"] = steps
            group["obs/eef"] = rng.normal(size=(steps, 3))
            group["obs/finger"] = rng.normal(size=(steps, 1))
            group["obs/cubes"] = rng.normal(size=(steps, 6))
            group["obs/camera"] = np.zeros((steps, 8, 8, 3), dtype=np.uint8)
            group["act"] = rng.normal(size=(steps, 4))
            group["rewards"] = np.zeros(steps)
        file["mask/left"] = np.array([b"demo_2"])
        file["mask/right"] = np.array([b"demo_10"])
        file["mask/train"] = np.array([b"demo_2", b"demo_10"])
    mapping = {"ee_position": ("eef", 3), "gripper_opening": ("finger", 1),
               "objects": ("cubes", 6)}
    demos, env_args = read(path, obs_keys=mapping, actions=("act", 4),
                           target_masks=["left", "right"])
    assert env_args is None
    assert [(d["name"], d["target"], len(d["actions"]), d["mode"]) for d in demos] == [
        ("demo_2", "left", 3, None), ("demo_10", "right", 4, None)]
    with h5py.File(path) as file:
        np.testing.assert_array_equal(demos[1]["obs"]["objects"], file["data/demo_10/obs/cubes"])


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_non_finite_values_are_refused_and_nothing_is_written(tmp_path, value):
    path = tmp_path / "dataset.hdf5"
    bad = demo(5, 1, SECOND)
    bad["obs"]["object"][3, 2] = value
    with pytest.raises(ds.DatasetError, match=r"data/demo_1/obs/object: .* at step 3, column 2"):
        write(path, [demo(4, 0, FIRST), bad])
    assert os.listdir(tmp_path) == []


def test_a_failed_write_keeps_the_previous_file_and_no_partial_one(tmp_path):
    path = tmp_path / "dataset.hdf5"
    write(path, [demo(4, 0, FIRST)])
    before = path.read_bytes()
    with pytest.raises(TypeError):
        # An attribute h5py cannot store fails midway through writing the temporary file.
        ds.write_dataset(str(path), [dict(demo(4, 0, FIRST), attrs={"target": object()})],
                         "{}", {})
    assert path.read_bytes() == before
    assert os.listdir(tmp_path) == ["dataset.hdf5"]


def test_stored_non_finite_values_are_refused_on_read(tmp_path):
    path = tmp_path / "dataset.hdf5"
    write(path, [demo(4, 0, FIRST), demo(5, 1, SECOND)])
    with h5py.File(path, "r+") as file:
        file["data/demo_1/actions"][2, 0] = np.nan
    with pytest.raises(ds.DatasetError, match=r"data/demo_1/actions: nan at step 2, column 0"):
        read(path)


def test_a_missing_key_names_the_demo_and_what_is_there(tmp_path):
    path = tmp_path / "dataset.hdf5"
    write(path, [demo(4, 0, FIRST)])
    mapping = dict(OURS, ee_position=("eef_pos", 3))
    with pytest.raises(ds.DatasetError, match=r"data/demo_0: no 'obs/eef_pos'; its obs/ holds "
                                              r"\['object', 'robot0_eef_pos'"):
        read(path, obs_keys=mapping)


def test_shape_mismatches_are_refused(tmp_path):
    path = tmp_path / "dataset.hdf5"
    write(path, [demo(4, 0, FIRST)])
    with pytest.raises(ds.DatasetError, match=r"obs/object: shape \(4, 6\), expected \(T, 7\)"):
        read(path, obs_keys=dict(OURS, objects=("object", 7)))
    short = demo(4, 0, FIRST)
    short["obs"]["object"] = short["obs"]["object"][:3]
    with pytest.raises(ds.DatasetError, match=r"demo_0/obs/object: 3 rows, but the demo has 4"):
        write(tmp_path / "other.hdf5", [short])
    with h5py.File(path, "r+") as file:
        file["data/demo_0"].attrs["num_samples"] = 9
    with pytest.raises(ds.DatasetError, match=r"num_samples = 9, but actions has 4 rows"):
        read(path)


def test_a_width_of_none_takes_any_width_but_still_two_dimensions_and_t_rows(tmp_path):
    path = tmp_path / "dataset.hdf5"
    wide = demo(4, 0, FIRST)
    wide["obs"]["object"] = np.random.default_rng(5).normal(size=(4, 7))  # e.g. a slide + 2 cubes
    write(path, [wide])
    back, _ = read(path)
    np.testing.assert_array_equal(back[0]["obs"]["objects"], wide["obs"]["object"])
    with h5py.File(path, "r+") as file:
        del file["data/demo_0/obs/object"]
        file["data/demo_0/obs/object"] = np.zeros(4)
    with pytest.raises(ds.DatasetError, match=r"obs/object: shape \(4,\), expected \(T, D\)"):
        read(path)
    with h5py.File(path, "r+") as file:
        del file["data/demo_0/obs/object"]
        file["data/demo_0/obs/object"] = np.zeros((3, 7))
    with pytest.raises(ds.DatasetError, match=r"obs/object: 3 rows, but the demo has 4 steps"):
        read(path)


def test_an_unknown_target_is_refused(tmp_path):
    path = tmp_path / "dataset.hdf5"
    unlabelled = demo(4, 0, FIRST)
    unlabelled["attrs"] = {}
    write(path, [unlabelled], masks={})
    with pytest.raises(ds.DatasetError, match=r"demo_0: no attribute 'target'.*target is unknown"):
        read(path)


def test_empty_truncated_and_foreign_files_are_clear_errors(tmp_path):
    empty = tmp_path / "empty.hdf5"
    empty.write_bytes(b"")
    with pytest.raises(ds.DatasetError, match="the file is empty"):
        read(empty)
    path = tmp_path / "dataset.hdf5"
    write(path, [demo(400, 0, FIRST)])
    truncated = tmp_path / "truncated.hdf5"
    truncated.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    with pytest.raises(ds.DatasetError, match="truncated"):
        read(truncated)
    with pytest.raises(ds.DatasetError, match="no such file"):
        read(tmp_path / "absent.hdf5")
    with h5py.File(tmp_path / "other.hdf5", "w") as file:
        file["something"] = np.zeros(3)
    with pytest.raises(ds.DatasetError, match="no group 'data'"):
        read(tmp_path / "other.hdf5")
    with h5py.File(tmp_path / "none.hdf5", "w") as file:
        file.create_group("data")
    with pytest.raises(ds.DatasetError, match="holds no demonstrations"):
        read(tmp_path / "none.hdf5")


def test_the_same_demos_give_the_same_bytes(tmp_path):
    import time
    demos = [demo(5, 0, FIRST), demo(7, 1, SECOND)]
    write(tmp_path / "a.hdf5", demos)
    time.sleep(1.1)  # HDF5 stamps objects with the time in seconds unless told not to
    write(tmp_path / "b.hdf5", demos)
    assert (tmp_path / "a.hdf5").read_bytes() == (tmp_path / "b.hdf5").read_bytes()


def test_a_corrupted_chunk_is_an_error_naming_file_and_dataset(tmp_path):
    path = tmp_path / "dataset.hdf5"
    write(path, [demo(40, 0, FIRST), demo(30, 1, SECOND)])
    with h5py.File(path) as file:
        dataset = file["data/demo_1/obs/object"]
        assert dataset.fletcher32  # HDF5's own checksum, readable by any HDF5 reader
        offset = dataset.id.get_chunk_info(0).byte_offset
    # 400 bytes inside the observations overwritten.
    raw = bytearray(path.read_bytes())
    raw[offset + 8:offset + 408] = bytes(400)
    path.write_bytes(bytes(raw))
    with pytest.raises(ds.DatasetError, match=r"dataset\.hdf5: data/demo_1/obs/object: corrupted"):
        read(path)


def test_a_file_without_checksums_still_reads(tmp_path):
    # As recorded elsewhere: plain contiguous datasets, no filter.
    path = tmp_path / "plain.hdf5"
    original = demo(6, 2, FIRST)
    with h5py.File(path, "w") as file:
        group = file.create_group("data/demo_0")
        group.attrs["target"] = FIRST
        group["actions"] = original["actions"]
        for key, value in original["obs"].items():
            group[f"obs/{key}"] = value
    (back,), _ = read(path)
    np.testing.assert_array_equal(back["obs"]["objects"], original["obs"]["object"])

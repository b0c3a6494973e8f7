"""Demonstration datasets in robomimic's HDF5 layout, read and written with h5py.

Layout (robomimic, "Dataset Structure"):

    data/                      attrs: total (sum of num_samples), env_args (JSON string)
      demo_0/                  attrs: num_samples (T), and per-demo attributes (target, mode)
        obs/<key>              (T, D) float64, one row per control step
        actions                (T, D_a) float64
      demo_1/ ...
    mask/<name>                names of the demos in that subset (bytes), e.g. one per target

A file is written to a temporary name in the same folder and renamed when complete, so a
reader never sees it half-written under its final name. Every problem with a file raises
DatasetError naming the file, the demo and the key.
"""

import io
import json
import os
import re

import h5py
import numpy as np


class DatasetError(ValueError):
    """A dataset that cannot be written or read; the message names the file, demo and key."""


def temporary_path(path: str) -> str:
    """`dir/.name.partial.ext` next to `path` (the rename into place stays atomic)."""
    folder, name = os.path.split(path)
    stem, extension = os.path.splitext(name)
    return os.path.join(folder, f".{stem}.partial{extension}")


def _check_rows(where: str, array, width: int | None = None, rows: int | None = None) -> np.ndarray:
    """`array` as float64 (T, width) with T >= 1 rows (T == rows when given), all finite."""
    try:
        array = np.asarray(array, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise DatasetError(f"{where}: not numbers ({error})") from error
    if array.ndim != 2 or array.shape[0] < 1 or (width is not None and array.shape[1] != width):
        wanted = f"(T, {width})" if width is not None else "(T, D)"
        raise DatasetError(f"{where}: shape {array.shape}, expected {wanted} with T >= 1")
    if rows is not None and array.shape[0] != rows:
        raise DatasetError(f"{where}: {array.shape[0]} rows, but the demo has {rows} steps")
    bad = ~np.isfinite(array)
    if bad.any():
        step, column = np.argwhere(bad)[0]
        raise DatasetError(f"{where}: {array[step, column]} at step {step}, column {column}: "
                           "values must be finite")
    return array


def write_dataset(path: str, demos: list, env_args: str, masks: dict,
                  temporary: str | None = None) -> None:
    """Writes demos as `data/demo_<i>` in list order.

    demos: list of dicts with "obs" (key -> (T, D) array), "actions" ((T, D_a) array) and
    "attrs" (name -> str or number); env_args: a JSON string; masks: name -> list of demo
    indices. Nothing is left under `path` or the temporary name if any check fails.
    """
    json.loads(env_args)  # must be JSON: robomimic parses it
    temporary = temporary or temporary_path(path)
    checked = []
    for index, demo in enumerate(demos):
        where = f"{path}: data/demo_{index}"
        actions = _check_rows(f"{where}/actions", demo["actions"])
        obs = {key: _check_rows(f"{where}/obs/{key}", value, rows=len(actions))
               for key, value in demo["obs"].items()}
        checked.append((obs, actions, demo.get("attrs", {})))
    # Built in memory, then written in one go: a full disk or a read-only folder is then one
    # OSError of a plain write (HDF5 itself, failing mid-file, floods tracebacks and can crash).
    image = io.BytesIO()
    with h5py.File(image, "w") as file:
        data = file.create_group("data")
        for index, (obs, actions, attrs) in enumerate(checked):
            group = data.create_group(f"demo_{index}")
            group.attrs["num_samples"] = len(actions)
            for name, value in attrs.items():
                group.attrs[name] = value
            # No modification times: the same demos give the same bytes. HDF5's own
            # Fletcher-32 checksum on every chunk: a corrupted byte is a read error.
            group.create_dataset("actions", data=actions, track_times=False,
                                 fletcher32=True)
            for key, value in obs.items():
                group.create_dataset(f"obs/{key}", data=value, track_times=False,
                                     fletcher32=True)
        data.attrs["total"] = sum(len(actions) for _, actions, _ in checked)
        data.attrs["env_args"] = env_args
        mask = file.create_group("mask")
        for name, indices in sorted(masks.items()):
            mask.create_dataset(name, data=np.array([f"demo_{i}".encode() for i in indices],
                                                    dtype="S"), track_times=False)
    try:
        with open(temporary, "wb") as out:
            out.write(image.getbuffer())
            out.flush()
            os.fsync(out.fileno())
        os.replace(temporary, path)
    except OSError as error:
        if os.path.exists(temporary):
            os.remove(temporary)
        raise DatasetError(f"cannot write {path}: {error.strerror or error}") from error
    except BaseException:
        if os.path.exists(temporary):
            os.remove(temporary)
        raise


def _demo_order(name: str):
    """robomimic's order: demo_2 before demo_10; other names after, alphabetically."""
    match = re.fullmatch(r"demo_(\d+)", name)
    return (0, int(match.group(1)), "") if match else (1, 0, name)


def _text(value) -> str:
    return value.decode() if isinstance(value, bytes) else str(value)


def _open(path: str) -> h5py.File:
    if not os.path.exists(path):
        raise DatasetError(f"{path}: no such file")
    if os.path.getsize(path) == 0:
        raise DatasetError(f"{path}: the file is empty (0 bytes)")
    try:
        return h5py.File(path, "r")
    except OSError as error:
        raise DatasetError(f"{path}: not a readable HDF5 file, truncated or still being "
                           f"written? ({error})") from error


def read_dataset(path: str, obs_keys: dict, actions: tuple, target_attribute: str,
                 target_masks: list) -> tuple:
    """Reads every `data/<demo>` of a robomimic-layout file.

    obs_keys: our name -> (key under obs/, width D, or None for any width: still (T, D));
    actions: (key, width D_a); a demo's target is its attribute `target_attribute`, else the
    one mask of `target_masks` that lists it.
    Returns (demos, env_args): demos a list, in robomimic's order, of dicts with "name", "obs"
    (our name -> (T, D) float64), "actions" (T, D_a), "target" and "mode" (None if absent);
    env_args the JSON string, or None.
    """
    with _open(path) as file:
        try:
            return _read(file, path, obs_keys, actions, target_attribute, target_masks)
        except (OSError, KeyError, RuntimeError) as error:
            raise DatasetError(f"{path}: cannot read ({error}); is the file truncated?") from error


def _member(group, where: str, relative: str):
    """The dataset `relative` inside a demo group, read whole; a chunk whose Fletcher-32
    checksum fails (files written with it, as ours are) is an error naming it."""
    if relative not in group:
        present = sorted(group["obs"].keys()) if "obs" in group else []
        raise DatasetError(f"{where}: no {relative!r}; its obs/ holds {present}")
    try:
        return group[relative][()]
    except OSError as error:
        # HDF5 reports a failed Fletcher-32 check as a filter failure.
        if "filter returned failure" in str(error) or "Fletcher32" in str(error):
            raise DatasetError(f"{where}/{relative}: corrupted: a chunk fails its HDF5 "
                               f"Fletcher-32 checksum ({error})") from error
        raise


def _masks_by_demo(file, names: list) -> dict:
    """demo name -> the masks among `names` that list it."""
    listed = {}
    for mask in names:
        if "mask" in file and mask in file["mask"]:
            for demo in file["mask"][mask][()]:
                listed.setdefault(_text(demo), []).append(mask)
    return listed


def _read(file, path, obs_keys, actions, target_attribute, target_masks):
    if "data" not in file:
        raise DatasetError(f"{path}: no group 'data': not a robomimic-layout file")
    data = file["data"]
    names = sorted(data.keys(), key=_demo_order)
    if not names:
        raise DatasetError(f"{path}: data/ holds no demonstrations")
    masked = _masks_by_demo(file, target_masks)
    action_key, action_width = actions
    demos = []
    for name in names:
        group = data[name]
        where = f"{path}: data/{name}"
        action_rows = _check_rows(f"{where}/{action_key}", _member(group, where, action_key),
                                  action_width)
        obs = {ours: _check_rows(f"{where}/obs/{key}", _member(group, where, f"obs/{key}"),
                                 width, len(action_rows))
               for ours, (key, width) in obs_keys.items()}
        if "num_samples" in group.attrs and int(group.attrs["num_samples"]) != len(action_rows):
            raise DatasetError(f"{where}: num_samples = {int(group.attrs['num_samples'])}, but "
                               f"{action_key} has {len(action_rows)} rows")
        if target_attribute in group.attrs:
            target = _text(group.attrs[target_attribute])
        elif len(masked.get(name, [])) == 1:
            target = masked[name][0]
        else:
            raise DatasetError(
                f"{where}: no attribute {target_attribute!r}, and listed in "
                f"{len(masked.get(name, []))} of the masks {target_masks}: its target is unknown")
        mode = _text(group.attrs["mode"]) if "mode" in group.attrs else None
        demos.append({"name": name, "obs": obs, "actions": action_rows, "target": target,
                      "mode": mode})
    env_args = _text(data.attrs["env_args"]) if "env_args" in data.attrs else None
    return demos, env_args

"""Checkpoints: the full state of every model plus clock, schedules and RNG, in one HDF5 file.

Written to ``<path>.tmp`` and renamed, so a crash while writing never destroys the previous
checkpoint.  Layout: ``/models/<name>/arrays/*`` (datasets), ``/models/<name>`` attrs
(scalars, RNG state as JSON), ``/`` attrs (case text, simulation state as JSON).
"""
from __future__ import annotations

import json
import os
from pathlib import Path

import h5py
import numpy as np


def save_checkpoint(path, models: dict, sim_state: dict, case_text: str = "") -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    with h5py.File(tmp, "w") as f:
        f.attrs["format"] = "tisim-checkpoint-1"
        f.attrs["case_text"] = case_text
        f.attrs["simulation"] = json.dumps(sim_state)
        for name, sd in models.items():
            g = f.create_group(f"models/{name}")
            for k, v in sd["arrays"].items():
                g.create_dataset(f"arrays/{k}", data=np.asarray(v))
            g.attrs["scalars"] = json.dumps(sd["scalars"])
            g.attrs["rng"] = json.dumps(sd.get("rng"))
    os.replace(tmp, path)
    return path


def load_checkpoint(path) -> dict:
    """{'case_text', 'simulation', 'models': {name: state_dict}}."""
    out = {"models": {}}
    with h5py.File(path, "r") as f:
        if f.attrs.get("format") != "tisim-checkpoint-1":
            raise ValueError(f"{path} is not a tisim checkpoint")
        out["case_text"] = str(f.attrs["case_text"])
        out["simulation"] = json.loads(f.attrs["simulation"])
        for name, g in f["models"].items():
            out["models"][name] = dict(arrays={k: v[...] for k, v in g["arrays"].items()},
                                       scalars=json.loads(g.attrs["scalars"]), rng=json.loads(g.attrs["rng"]))
    return out

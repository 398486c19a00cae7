"""Exporters of the robot-motion dataset.

PHUMA release layout: one ``.npy`` file per chunk holding a pickled dict ``{"root_trans": (N, 3)
float32 world pelvis position (Z-up, m), "root_ori": (N, 4) float32 **xyzw** quaternion,
"dof_pos": (N, n) float32 joint angles (rad) in the model's joint order, "fps": float}``, at
``<out>/<robot>/<source>/<chunk id with '/' -> '__'>.npy`` (source folders keep clip ids from
colliding). Trainers that read PHUMA's released data load it with
``np.load(path, allow_pickle=True).item()``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from pipeline.io.parquet import atomic_write_bytes
from pipeline.rotations import wxyz_to_xyzw


def phuma_record(row: pd.Series) -> dict[str, object]:
    """The PHUMA dict of one robot-motion row (as read by pandas)."""
    return {
        "root_trans": np.stack(row["root_pos"]).astype(np.float32),
        "root_ori": wxyz_to_xyzw(np.stack(row["root_quat"])).astype(np.float32),
        "dof_pos": np.stack(row["joint_pos"]).astype(np.float32),
        "fps": float(row["fps"]),
    }


def export_phuma(table: pd.DataFrame, out_dir: str | Path) -> list[Path]:
    """Write every row of a robot-motion table (with ``robot`` and ``source`` partition columns)
    in the PHUMA layout; returns the files written."""
    import io

    written = []
    for _, row in table.iterrows():
        name = str(row["chunk_id"]).replace("/", "__") + ".npy"
        path = Path(out_dir) / str(row["robot"]) / str(row["source"]) / name
        buffer = io.BytesIO()
        np.save(buffer, np.array(phuma_record(row), dtype=object), allow_pickle=True)
        atomic_write_bytes(path, buffer.getvalue())
        written.append(path)
    return written

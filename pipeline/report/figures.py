"""The report's figures as PNG bytes (matplotlib, Agg backend, deterministic bytes): the quality
radar chart per robot (the paper's Figure 2b), bar charts, one clip's foot series over time and
one clip's figures against the dataset's distributions."""

from __future__ import annotations

import io

import numpy as np
import pandas as pd

from pipeline.report.summary import QUALITY
from pipeline.retarget.metrics import CONTACT_TOLERANCE_M, SKATING_SPEED_MS
from pipeline.skeleton import FOOT_REGIONS


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _png(fig, dpi: int = 100, tight: bool = True) -> bytes:
    """The figure as PNG bytes: with ``tight`` cropped to what it draws (``bbox_inches="tight"``,
    one more layout pass when saving), without it the whole figure, for the figures that set
    their own margins (the clip pages' figures, drawn twice for every clip page)."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi, bbox_inches="tight" if tight else None, metadata={"Software": None})
    _pyplot().close(fig)
    return buffer.getvalue()


def radar_chart(quality: pd.DataFrame, robot: str) -> bytes:
    """The five quality metrics of every method of ``robot`` on a radar chart."""
    plt = _pyplot()
    angles = np.linspace(0, 2 * np.pi, len(QUALITY), endpoint=False)
    fig, ax = plt.subplots(figsize=(5, 5), subplot_kw={"polar": True})
    for _, row in quality[quality.robot == robot].iterrows():
        values = [row[q] for q in QUALITY]
        ax.plot([*angles, angles[0]], [*values, values[0]], label=row["method"])
    ax.set_xticks(angles, [q.replace("_", " ") for q in QUALITY])
    ax.set_ylim(0, 100)
    ax.set_title(f"{robot}: retargeting quality (%)")
    ax.legend(loc="lower left", bbox_to_anchor=(0.9, -0.1), fontsize=8)
    return _png(fig)


def bar_chart(frame: pd.DataFrame, x: str, columns: list[str], title: str) -> bytes:
    """Grouped bars of ``columns`` over ``x``."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 3.5))
    frame.set_index(x)[columns].plot.bar(ax=ax, rot=0)
    ax.set_title(title)
    return _png(fig)


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(start, stop) of every run of True in a 1-D mask (stop exclusive)."""
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)))


def clip_series_figure(frames: dict[str, np.ndarray], fps: float, title: str) -> bytes:
    """One chunk over time (seconds): the mean keypoint and bone-angle errors with the frames
    failing fidelity (red) and feasibility (purple) ticked, then per foot region the human
    (dashed) and robot (solid) sole heights (cm) and horizontal speeds (cm/s), the solver's
    contact labels shaded blue, the independent planted labels as a green strip, and the frames
    failing non-floating / non-penetration (on the heights) and non-skating (on the speeds) as
    red marks. ``frames``: the columns of one ``retarget_frames`` row as arrays."""
    plt = _pyplot()
    t = np.arange(len(frames["contacts"])) / fps
    fig, axes = plt.subplots(1 + len(FOOT_REGIONS), 2, figsize=(11, 10), sharex=True)
    top = [("keypoint_error_m", 100.0, "keypoint error (cm)"), ("orientation_error_deg", 1.0, "bone angle error (deg)")]
    for ax, (key, scale, label) in zip(axes[0], top):
        ax.plot(t, frames[key].reshape(-1) * scale, color="k", lw=1)
        ax.set_ylabel(label, fontsize=8)
        for mask, colour in ((frames["fidelity_fails"], "red"), (frames["feasibility_fails"], "purple")):
            fails = mask.reshape(-1)
            ax.plot(t[fails], np.full(fails.sum(), ax.get_ylim()[1]), "|", color=colour, ms=8)
    for r, region in enumerate(FOOT_REGIONS):
        contact, planted = frames["contacts"][:, r], frames["planted"][:, r]
        for ax, (kind, unit, limit) in zip(axes[1 + r], (("height", "cm", CONTACT_TOLERANCE_M),
                                                          ("speed", "cm/s", SKATING_SPEED_MS))):
            human, robot = frames[f"human_foot_{kind}"][:, r] * 100, frames[f"robot_foot_{kind}"][:, r] * 100
            for start, stop in _runs(contact):
                ax.axvspan(t[start], t[min(stop, len(t) - 1)], color="#cfe3ff", lw=0)
            ax.plot(t, human, "--", color="#555", lw=1, label="human")
            ax.plot(t, robot, color="#d95f02", lw=1.2, label="robot")
            ax.axhline(limit * 100, color="#999", lw=0.6, ls=":")
            if kind == "height":
                ax.axhline(-limit * 100, color="#999", lw=0.6, ls=":")
                fails = frames["floating_fails"][:, r] | frames["penetration_fails"][:, r]
            else:
                fails = frames["skating_fails"][:, r]
            ax.plot(t[fails], robot[fails], "o", color="red", ms=3, label="fails")
            low = ax.get_ylim()[0]
            ax.plot(t[planted], np.full(planted.sum(), low), "s", color="#1b9e77", ms=2, label="planted (joints)")
            ax.set_ylabel(f"{region.replace('_', ' ')}\n{kind} ({unit})", fontsize=8)
            ax.tick_params(labelsize=7)
    axes[1, 1].legend(fontsize=7, loc="upper right")
    for ax in axes[-1]:
        ax.set_xlabel("time (s)", fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.subplots_adjust(left=0.08, right=0.99, bottom=0.05, top=0.95, wspace=0.18, hspace=0.12)
    return _png(fig, dpi=72, tight=False)


#: The per-clip figures set against the dataset's distribution: (column, axis label).
DISTRIBUTIONS = (("mpjpe_cm", "fidelity error: MPJPE (cm)"),
                 ("contact_height_cm", "robot foot height at contact (cm)"),
                 ("contact_speed_cms", "robot foot speed at contact (cm/s)"))


def distribution_figure(dataset: pd.DataFrame, clip: pd.Series, robot: str) -> bytes:
    """Histograms across the robot's clips (``dataset``: one row per chunk with the
    :data:`DISTRIBUTIONS` columns) with this clip's value as a red line."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(DISTRIBUTIONS), figsize=(11, 2.4))
    for ax, (column, label) in zip(axes, DISTRIBUTIONS):
        values = dataset[column].to_numpy(np.float64)
        values = values[np.isfinite(values)]
        ax.hist(values, bins=min(30, max(5, len(values) // 3)), color="#9bb7d4")
        if np.isfinite(clip[column]):
            ax.axvline(clip[column], color="red", lw=1.5)
        ax.set_xlabel(label, fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0].set_ylabel(f"{robot} clips", fontsize=8)
    fig.subplots_adjust(left=0.06, right=0.99, bottom=0.2, top=0.96, wspace=0.15)
    return _png(fig, dpi=72, tight=False)

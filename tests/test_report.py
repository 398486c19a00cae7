"""The report: its tables from hand-made metrics, and the headless-Chromium check that catches
a broken page (the pipeline's own report is checked in tests/test_dvc_pipeline.py)."""

from pathlib import Path

import pandas as pd
import pytest

import numpy as np

from pipeline.report.clips import clip_foot_values, failing_frames, select_clips
from pipeline.report.site import write_report
from pipeline.report.summary import curation_table, dataset_table, independent_table, quality_table, tracking_table
from tests.chromium import load_page

CURATION = {"synthetic": {"input_clips": 4, "input_hours": 0.1, "chunks": 10, "kept_chunks": 8, "kept_hours": 0.08,
                          "rejections": {"root_jerk": 1, "foot_contact": 2}}}
_FIGURES = {"joint_feasibility": 100.0, "non_floating": 99.0, "non_penetration": 98.0, "non_skating": 90.0,
            "non_floating_planted": 97.0, "non_penetration_planted": 98.0, "non_skating_planted": 91.0,
            "non_skating_all_contact": 89.0, "mpjpe_cm": 2.0, "clips": 8, "failed_clips": 0}
QUALITY = {"g1": {"compared_chunks": 8, "dataset": {"motion_fidelity": 98.0, **_FIGURES, "clips": 20},
                  "methods": {m: {"motion_fidelity": f, **_FIGURES} for m, f in (("ik", 20.0), ("physink", 99.0))}}}
TRACKING = {"g1": {"teacher": {"held_out": {"15cm": {"total": 50.0, "stationary": 100.0, "angular": None,
                                                     "vertical": 0.0, "horizontal": 50.0}}}}}


def test_tables_from_hand_made_metrics():
    cur = curation_table(CURATION)
    assert cur.loc[0, "retention_%"] == 80.0 and cur.loc[0, "rejected_foot_contact"] == 2
    q = quality_table(QUALITY)
    assert list(q.method) == ["ik", "physink"] and q.motion_fidelity.tolist() == [20.0, 99.0]
    independent = independent_table(QUALITY)
    assert list(independent.method) == ["ik", "physink", "dataset"] and independent.clips.tolist() == [8, 8, 20]
    assert independent.non_skating_planted.tolist() == [91.0] * 3
    t = tracking_table(TRACKING)
    assert t.iloc[0][["policy", "test_set", "threshold", "total"]].tolist() == ["teacher", "held_out", "15cm", 50.0]
    motion = pd.DataFrame({"robot": "g1", "source": ["a", "a", "b"], "chunk_id": ["x", "y", "z"],
                           "num_frames": [120, 60, 30], "fps": 30.0})
    clips = pd.DataFrame({"robot": "g1", "chunk_id": ["x", "y"], "category": ["angular", "angular"]})
    d = dataset_table(motion, clips).set_index("source")
    assert d.loc["a", "clips"] == 2 and d.loc["a", "frames"] == 180 and d.loc["a", "hours"] == pytest.approx(6 / 3600)
    assert d.loc["a", "angular"] == 2 and pd.isna(d.loc["b", "angular"])


def test_chromium_check_passes_a_good_page_and_catches_a_broken_one(tmp_path):
    parts = {"dataset": pd.DataFrame({"source": ["a"], "clips": [1]}), "curation": curation_table(CURATION),
             "quality": quality_table(QUALITY), "independent": independent_table(QUALITY),
             "tracking": tracking_table(TRACKING)}
    write_report(tmp_path / "good", parts, [], "Previews were not rendered: no GL", None)
    good = load_page(tmp_path / "good" / "index.html")
    assert good["errors"] == [] and good["broken_images"] == [] and good["images"] == 2  # a radar chart, the rejections chart
    assert good["title"] == "PHUMA pipeline report"
    (tmp_path / "good" / "radar_g1.png").unlink()
    broken = load_page(tmp_path / "good" / "index.html")
    assert len(broken["broken_images"]) == 1 and broken["broken_images"][0].endswith("radar_g1.png")
    assert any("ERR_FILE_NOT_FOUND" in e for e in broken["errors"])


def test_previews_without_an_opengl_backend_are_skipped_with_the_reason(tmp_path):
    """With a GL backend that cannot render (here one that is not a real backend), the previews
    stage renders nothing, records why, and succeeds."""
    import json
    import os
    import subprocess
    import sys

    from tests.conftest import ROOT, SHARED

    env = {**os.environ, "MUJOCO_GL": "no-such-backend", "PHUMA_SHARED": str(SHARED)}
    out = subprocess.run([sys.executable, "-m", "stages.previews", f"catalog.roots.data={tmp_path}"],
                         cwd=ROOT, env=env, capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
    index = json.loads((tmp_path / "previews" / "index.json").read_text())
    assert index["rendered"] is False and index["previews"] == []
    assert "MUJOCO_GL=no-such-backend" in index["reason"]
    assert "not rendered" in out.stdout + out.stderr


def _metrics(n: int) -> pd.DataFrame:
    rows = {"robot": "g1", "source": "s", "chunk_id": [f"c{i:02d}" for i in range(n)], "mpjpe_cm": 2.0,
            **{q: 100.0 for q in ("motion_fidelity", "joint_feasibility", "non_floating", "non_penetration",
                                  "non_skating")}}
    return pd.DataFrame(rows)


def test_clip_selection_keeps_the_worst_of_each_metric_then_samples_evenly():
    metrics = _metrics(20)
    metrics.loc[7, "non_skating"] = 80.0
    metrics.loc[3, "non_skating"] = 90.0
    metrics.loc[12, "motion_fidelity"] = 50.0
    metrics.loc[15, "mpjpe_cm"] = 9.0
    metrics.loc[5, "non_floating"] = float("nan")  # no contact pairs: never the worst
    chosen = select_clips(metrics, 6)
    why = dict(zip(chosen.chunk_id, chosen.why))
    assert why["c07"] == "worst non_skating" and why["c12"] == "worst motion_fidelity" and why["c15"] == "worst mpjpe_cm"
    assert len(chosen) == 6 and sum(w == "sample" for w in why.values()) == 3
    assert "worst joint_feasibility" not in why.values()  # perfect everywhere: no worst one
    samples = sorted(c for c, w in why.items() if w == "sample")
    assert samples == ["c00", "c09", "c19"]  # evenly spaced over the other 17, ends included
    assert chosen.equals(select_clips(metrics.sample(frac=1.0, random_state=1), 6))  # order of rows is irrelevant
    assert list(select_clips(_metrics(3), 6).why) == ["all"] * 3
    assert len(select_clips(metrics, None)) == 20


def test_failing_frames_and_foot_values_of_one_chunk():
    contacts = np.zeros((6, 4), bool)
    contacts[1:4, 1] = True
    skating = np.zeros((6, 4), bool)
    skating[[1, 2], 1] = True
    frames = {"fidelity_fails": np.array([[0], [1], [1], [0], [1], [0]], bool),
              "feasibility_fails": np.zeros((6, 1), bool), "floating_fails": np.zeros((6, 4), bool),
              "penetration_fails": np.zeros((6, 4), bool), "skating_fails": skating}
    assert failing_frames(frames) == {"fidelity_fails": "1-2, 4", "feasibility_fails": "none", "floating_fails": "none",
                                      "penetration_fails": "none", "skating_fails": "left_toe: 1-2"}
    height = np.full((6, 4), 0.05)
    height[1:4, 1] = [0.0, 0.01, 0.02]
    speed = np.zeros((6, 4))
    speed[1:4, 1] = [0.1, 0.2, 0.3]
    table = pd.DataFrame({"robot": ["g1", "g1"], "source": "s", "chunk_id": ["a", "b"], "contacts": [list(contacts), list(contacts & False)],
                          "robot_foot_height": [list(height)] * 2, "robot_foot_speed": [list(speed)] * 2})
    values = clip_foot_values(table).set_index("chunk_id")
    assert np.isclose(values.loc["a", "contact_height_cm"], 1.0) and np.isclose(values.loc["a", "contact_speed_cms"], 20.0)
    assert np.isnan(values.loc["b", "contact_height_cm"])  # never in contact


def _rendered_in_own_process(render, out: Path) -> dict[str, np.ndarray]:
    """What ``render(out)`` (a function of this module) saved, run in a new Python process where
    MuJoCo is first imported with the GL backend the previews use (``MUJOCO_GL``, default egl):
    MuJoCo picks its backend once, at import, and a pytest worker may have imported it already."""
    import os
    import subprocess
    import sys

    from tests.conftest import ROOT

    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    code = f"from tests.test_report import {render.__name__}; {render.__name__}({str(out)!r})"
    run = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr
    return dict(np.load(out))


def render_reused_and_fresh(out: str) -> None:
    """Frames of two motions of the 29-DoF G1 (its light follows the pelvis) with the human
    skeleton beside it: both drawn by one renderer, and the second again by a new one, saved to
    ``out`` (npz). Run in a process of its own, where MuJoCo is first imported with the GL
    backend the previews use (it picks its backend once, at import)."""
    from pipeline.export.preview import PreviewRenderer, gl_status
    from pipeline.skeleton import SMPL_PARENTS
    from tests.conftest import SHARED

    ok, detail = gl_status()
    if not ok:
        raise SystemExit(detail)
    mjcf = SHARED / "robots" / "g1_29dof" / "g1.xml"
    rng = np.random.default_rng(3)
    motions = []
    for shift in (0.0, 1.5):  # two motions in different places, joints bent at random
        qpos = np.zeros((6, 36))
        qpos[:, :3] = [shift, -shift, 0.75]
        qpos[:, 3] = 1.0
        qpos[:, 7:] = rng.uniform(-0.4, 0.4, size=(6, 29)).cumsum(0) / 3
        human = qpos[:, None, :3] + rng.normal(scale=0.3, size=(6, 22, 3))
        motions.append((qpos, human))
    with PreviewRenderer(mjcf, (160, 120)) as renderer:
        first = renderer.frames(motions[0][0], 30.0, 30.0, motions[0][1], SMPL_PARENTS)
        after = renderer.frames(motions[1][0], 30.0, 30.0, motions[1][1], SMPL_PARENTS)
    with PreviewRenderer(mjcf, (160, 120)) as fresh:
        alone = fresh.frames(motions[1][0], 30.0, 30.0, motions[1][1], SMPL_PARENTS)
    np.savez(out, first=np.stack(first), after=np.stack(after), alone=np.stack(alone))


def test_a_binary_stl_reads_as_merged_vertices_and_other_files_do_not(tmp_path):
    """:func:`~pipeline.export.preview.binary_stl` on the G1's meshes: every triangle's corners,
    with equal corners one vertex; an ASCII STL and a truncated binary one read as ``None``."""
    from pipeline.export.preview import binary_stl
    from tests.conftest import SHARED

    record = np.dtype([("normal", "<f4", 3), ("corners", "<f4", (3, 3)), ("attribute", "<u2")])
    for path in sorted((SHARED / "robots" / "g1" / "meshes").glob("*.STL"))[:8]:
        data = path.read_bytes()
        corners = np.frombuffer(data, record, int(np.frombuffer(data, np.uint32, 1, 80)[0]), 84)["corners"]
        vertices, faces = binary_stl(path)
        assert np.array_equal(vertices[faces], corners), path
        assert len(np.unique(vertices, axis=0)) == len(vertices) < faces.size, path  # shared corners merged
    ascii_stl = tmp_path / "tri.stl"
    ascii_stl.write_text("solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
                         "endloop\nendfacet\nendsolid t\n")
    truncated = tmp_path / "cut.stl"
    truncated.write_bytes(data[:-10])
    assert binary_stl(ascii_stl) is None and binary_stl(truncated) is None


def _sphere_stl(path: Path, rings: int = 16, segments: int = 32) -> None:
    """A binary STL of a unit sphere, its triangles wound outwards (counter-clockwise seen from
    outside)."""
    theta, phi = np.linspace(0, np.pi, rings + 1), np.linspace(0, 2 * np.pi, segments + 1)
    grid = np.stack([np.sin(theta)[:, None] * np.cos(phi), np.sin(theta)[:, None] * np.sin(phi),
                     np.cos(theta)[:, None] * np.ones_like(phi)], -1)
    corners = []
    for i in range(rings):
        for j in range(segments):
            a, b, c, d = grid[i, j], grid[i + 1, j], grid[i + 1, j + 1], grid[i, j + 1]
            corners += [(a, b, c), (a, c, d)][1 if i == rings - 1 else 0:1 if i == 0 else 2]  # none degenerate
    record = np.dtype([("normal", "<f4", 3), ("corners", "<f4", (3, 3)), ("attribute", "<u2")])
    table = np.zeros(len(corners), record)
    table["corners"] = np.array(corners)
    path.write_bytes(b"\0" * 80 + np.array([len(corners)], "<u4").tobytes() + table.tobytes())


def test_decimated_meshes_keep_their_place_size_and_winding_a_mirrored_one_included(tmp_path):
    """GL-free: a sphere mesh drawn as it is and mirrored (scale -1 along x), decimated: MuJoCo
    places, scales and winds the decimated copy as the file (the same world extent, the volume
    outwards), and the drawn model has the fewer triangles."""
    import mujoco

    from pipeline.export.preview import _scene_model, decimate_meshes

    _sphere_stl(tmp_path / "ball.stl")
    (tmp_path / "robot.xml").write_text(
        "<mujoco><asset><mesh name='plain' file='ball.stl' scale='0.1 0.1 0.1'/><mesh name='mirrored' file='ball.stl' scale='-0.2 0.1 0.1'/>"
        "</asset><worldbody><body pos='0 0 1'><freejoint/><geom type='mesh' mesh='plain' pos='0.3 0 0'/>"
        "<geom type='mesh' mesh='mirrored' pos='-0.3 0 0' euler='0 0 30'/></body></worldbody></mujoco>")
    before, after = decimate_meshes(mujoco.MjSpec.from_file(str(tmp_path / "robot.xml")), 0.3)
    assert before == 2 * 960 and after < 0.4 * before
    models = [_scene_model(tmp_path / "robot.xml", detail) for detail in (1.0, 0.3)]
    assert models[1].mesh_facenum.sum() < 0.4 * models[0].mesh_facenum.sum()
    extents = []
    for model in models:
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        per_geom = []
        for geom in np.flatnonzero(model.geom_type == mujoco.mjtGeom.mjGEOM_MESH):
            mesh = model.geom_dataid[geom]
            vertices = model.mesh_vert[model.mesh_vertadr[mesh]:model.mesh_vertadr[mesh] + model.mesh_vertnum[mesh]]
            faces = model.mesh_face[model.mesh_faceadr[mesh]:model.mesh_faceadr[mesh] + model.mesh_facenum[mesh]]
            a, b, c = (vertices[faces[:, k]] for k in range(3))
            assert np.einsum("fi,fi->f", a, np.cross(b, c)).sum() > 0, (model.nmeshface, geom)  # wound outwards
            world = vertices @ data.geom_xmat[geom].reshape(3, 3).T + data.geom_xpos[geom]
            per_geom.append([world.min(0), world.max(0)])
        extents.append(np.array(per_geom))
    assert np.abs(extents[0] - extents[1]).max() < 0.01  # m: where and as large as the full meshes


def render_full_and_decimated(out: str) -> None:
    """Each robot in a few bent poses, seen by the previews' camera, drawn with every mesh
    triangle and with a tenth of them (the previews' default): the RGB frames, the masks of the
    pixels the robot covers (MuJoCo's segmentation rendering: a robot geom, not the floor) and
    the triangle counts, saved to ``out`` (npz). Run in a process of its own, as
    :func:`render_reused_and_fresh`."""
    import mujoco

    from pipeline.export.preview import PreviewRenderer, decimate_meshes, gl_status
    from tests.conftest import SHARED

    ok, detail = gl_status()
    if not ok:
        raise SystemExit(detail)
    rng = np.random.default_rng(5)
    saved = {}
    for robot, mjcf in (("g1", SHARED / "robots" / "g1" / "custom.xml"), ("h1_2", SHARED / "robots" / "h1_2" / "custom.xml")):
        model = mujoco.MjModel.from_xml_path(str(mjcf))
        qpos = np.tile(model.qpos0, (4, 1))
        qpos[:, 2] = 1.0
        qpos[:, 7:] = rng.uniform(-0.5, 0.5, size=(4, model.nq - 7))
        for detail in (1.0, 0.1):
            with PreviewRenderer(mjcf, (160, 120), detail) as preview:
                saved[f"{robot}_{detail}"] = np.stack(preview.frames(qpos, 30.0, 30.0))
                saved[f"{robot}_{detail}_drawn"] = np.array(preview.model.mesh_facenum.sum())
                scene_model, data = preview.model, preview.data
                floor = [g for g in range(scene_model.ngeom) if scene_model.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE]
                camera = mujoco.MjvCamera()  # the robot from the side, filling the frame's height
                camera.type, camera.distance, camera.azimuth, camera.elevation = mujoco.mjtCamera.mjCAMERA_FREE, 2.2, 90.0, -10.0
                with mujoco.Renderer(scene_model, 240, 320) as segmenter:
                    segmenter.enable_segmentation_rendering()
                    masks = []
                    for q in qpos:
                        data.qpos[:] = q
                        mujoco.mj_forward(scene_model, data)
                        camera.lookat[:] = [q[0], q[1], 0.6]
                        segmenter.update_scene(data, camera=camera)
                        ids, types = np.moveaxis(segmenter.render(), -1, 0)
                        masks.append((types == mujoco.mjtObj.mjOBJ_GEOM) & ~np.isin(ids, floor))
                saved[f"{robot}_{detail}_mask"] = np.stack(masks)
        saved[f"{robot}_faces"] = np.array(decimate_meshes(mujoco.MjSpec.from_file(str(mjcf)), 0.1))
    np.savez(out, **saved)


def test_decimated_meshes_draw_the_robot_where_the_full_meshes_do(tmp_path):
    """The previews draw each robot mesh with a tenth of its triangles (software GL's time per
    frame follows the triangle count): the decimated meshes keep their poses, so the pixels the
    robot covers are the full meshes' but for a few along its edges, and the frames differ in
    few pixels, on the G1 and the H1-2 in bent poses."""
    frames = _rendered_in_own_process(render_full_and_decimated, tmp_path / "frames.npz")
    for robot in ("g1", "h1_2"):
        before, after = frames[f"{robot}_faces"]
        assert before > 100_000 and after < 0.15 * before, (robot, before, after)
        assert frames[f"{robot}_1.0_drawn"] >= before > after >= frames[f"{robot}_0.1_drawn"] - (frames[f"{robot}_1.0_drawn"] - before)
        full, decimated = frames[f"{robot}_1.0"], frames[f"{robot}_0.1"]
        assert full.shape == decimated.shape == (4, 120, 160, 3)
        for a, b in zip(frames[f"{robot}_1.0_mask"], frames[f"{robot}_0.1_mask"]):
            assert a.mean() > 0.02  # the robot is in view
            assert (a & b).sum() / (a | b).sum() > 0.95, robot  # 0.97-0.98 measured; 0.6-0.7 with a mesh out of its frame
        assert (np.abs(full.astype(int) - decimated).max(-1) > 40).mean() < 0.01, robot  # 0.1-0.2% measured


def test_a_reused_preview_renderer_draws_each_motion_as_a_fresh_one_does(tmp_path):
    """The previews stage renders all of a robot's motions with one renderer: a motion drawn
    after another (the robot and the human skeleton beside it) comes out as it does from a new
    renderer, up to the rounding of a few pixels by the reused software-GL context."""
    frames = _rendered_in_own_process(render_reused_and_fresh, tmp_path / "frames.npz")
    first, after, alone = frames["first"], frames["after"], frames["alone"]
    assert after.shape == alone.shape == (6, 120, 160, 3) and after.dtype == np.uint8
    assert (first[0] != after[0]).any(-1).mean() > 0.02  # the two motions look different
    for a, b in zip(after, alone):
        differs = np.abs(a.astype(int) - b).max(-1)
        assert differs.max() <= 3 and (differs > 0).sum() <= 5

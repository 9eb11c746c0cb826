"""The Python module against its contract: trackers shaped like cv2's, parameters, errors, frames."""
import math

import numpy as np
import pytest

import tmtrack


def scene_frames(kind="satellite", frames=6, size=(160, 120)):
    scene = tmtrack.make_scene(kind, frames=frames, size=size)
    return scene, [scene.render(i) for i in range(1, frames + 1)]


def test_version_and_tracker_list_match_the_library():
    assert tmtrack.__version__.count(".") == 2
    names = [name for name, _ in tmtrack.trackers()]
    assert names == ["dtm", "tm", "rtm", "kcf", "csrt", "mosse", "mil", "medianflow", "tld"]


@pytest.mark.parametrize("name", [name for name, _ in tmtrack.trackers()])
def test_every_tracker_follows_a_few_frames(name):
    scene, frames = scene_frames()
    tracker = tmtrack.create(name)
    assert tracker.name == name
    tracker.init(frames[0], scene.truth(1)["box"])
    for i, frame in enumerate(frames[1:], start=2):
        r = tracker.update(frame)
        assert r.status in ("tracking", "coasting", "lost", "reacquired")
        assert r.update_ms >= 0.0
        if name in ("dtm", "rtm", "tm", "csrt"):
            assert r.ok and r.box is not None
            assert tmtrack.iou(r.box, scene.truth(i)["box"]) > 0.3, (i, r)


def test_result_has_the_fields_of_the_csv():
    scene, frames = scene_frames()
    tracker = tmtrack.create("dtm")
    tracker.init(frames[0], scene.truth(1)["box"])
    r = tracker.update(frames[1])
    for field in ("box", "status", "score", "update_ms", "centre", "predicted", "measured", "velocity", "cost", "dis",
                  "template_updated"):
        assert hasattr(r, field), field
    assert 0.0 <= r.score <= 1.0
    assert r.centre == pytest.approx((r.box[0] + r.box[2] / 2, r.box[1] + r.box[3] / 2))
    assert "tmtrack.Result(status=" in repr(r)


def test_dtm_reports_its_thresholds_and_what_set_their_spread():
    scene, frames = scene_frames(frames=12)
    assert tmtrack.create("tm").thresholds() is None
    tracker = tmtrack.create("dtm")
    tracker.init(frames[0], scene.truth(1)["box"])
    seen = []
    for frame in frames[1:]:
        t = tracker.thresholds()
        seen.append(t)
        assert t["typical"] == pytest.approx(t["level"] + 2 * t["spread"])
        assert t["reacquire"] == pytest.approx(t["level"] + 3 * t["spread"])
        assert t["lost"] >= t["level"] + 6 * t["spread"] - 1e-12
        assert t["spread"] >= max(t["level"], t["first_frame"]) / 4 - 1e-12  # the two floors
        assert 0.0 < t["first_frame"] <= 0.1
        tracker.update(frame)
    # Until 5 tracking frames are measured the spread is not; then it is, and s is at least what was measured.
    assert math.isnan(seen[0]["measured_spread"])
    assert not math.isnan(seen[-1]["measured_spread"])
    assert seen[-1]["spread"] >= seen[-1]["measured_spread"]


def test_params_come_from_the_one_field_list():
    fields = tmtrack.params("rtm")
    by_name = {f["name"]: f for f in fields}
    assert by_name["window_scale"]["default"] == 2.0
    assert by_name["window_scale"]["range"] == "in [1, 10]"
    assert by_name["camera_height_m"]["unit"] == "m"
    assert by_name["colour"]["default"] is True
    assert all(f["meaning"] for f in fields)
    pd = {f["name"]: f for f in tmtrack.params("pd")}
    assert "0 disables it" in pd["dead_zone_rad"]["meaning"]
    assert {"servo", "pd", "rover", "detector", "satellite", "ground", "dtm"} <= {n for n, _ in tmtrack.sections()}
    # dtm's fields are listed even before they are described
    assert [f["name"] for f in tmtrack.params("dtm")]


def test_params_override_and_read_back():
    tracker = tmtrack.create("rtm", params={"window_scale": 3, "colour": False, "mu": 0.25})
    p = tracker.params()
    assert p["window_scale"] == 3.0 and p["colour"] is False and p["mu"] == 0.25


def test_unknown_tracker_and_field_raise_key_error_with_the_library_message():
    with pytest.raises(KeyError, match="unknown tracker 'nope'; available trackers: dtm, tm, rtm"):
        tmtrack.create("nope")
    with pytest.raises(KeyError, match=r"unknown parameter 'rtm.nosuch'; known parameters of rtm: preset colour"):
        tmtrack.create("rtm", params={"nosuch": 1})
    with pytest.raises(KeyError, match="unknown parameter section"):
        tmtrack.params("nosuch")


def test_bad_parameter_values_raise_value_error_with_the_library_message():
    with pytest.raises(ValueError, match=r"rtm.window_scale must be in \[1, 10\], got 50"):
        tmtrack.create("rtm", params={"window_scale": 50})
    with pytest.raises(ValueError, match="parameter rtm.colour must be true or false, got 'maybe'"):
        tmtrack.create("rtm", params={"colour": "maybe"})
    with pytest.raises(ValueError, match="expected a bool, int, float or str"):
        tmtrack.create("rtm", params={"mu": [1]})


def test_bad_boxes_raise_value_error():
    _, frames = scene_frames(frames=2)
    tracker = tmtrack.create("dtm")
    with pytest.raises(ValueError, match="must have finite values and a positive width and height"):
        tracker.init(frames[0], (10, 10, 0, 5))
    with pytest.raises(ValueError, match="lies outside the 160x120 frame"):
        tracker.init(frames[0], (500, 500, 10, 10))
    with pytest.raises(ValueError, match=r"a box is \(x, y, width, height\)"):
        tracker.init(frames[0], (1, 2, 3))
    with pytest.raises(ValueError, match=r"a box is \(x, y, width, height\)"):
        tracker.init(frames[0], "abcd")


def test_update_before_init_and_a_changed_size_raise():
    _, frames = scene_frames(frames=2)
    tracker = tmtrack.create("tm")
    with pytest.raises(RuntimeError, match="update: the tracker 'tm' was not initialised"):
        tracker.update(frames[0])
    tracker.init(frames[0], (60, 40, 30, 30))
    with pytest.raises(ValueError, match="the frame is 80x60 but the tracker 'tm' was initialised on a 160x120"):
        tracker.update(np.zeros((60, 80), np.uint8))


def test_wrong_dtype_and_shape_are_rejected_with_a_clear_message():
    tracker = tmtrack.create("tm")
    with pytest.raises(ValueError, match="must be a numpy uint8 array .* got dtype float64"):
        tracker.init(np.zeros((120, 160, 3)), (10, 10, 20, 20))
    with pytest.raises(ValueError, match="must be H×W \\(grey\\) or H×W×3 \\(BGR\\), got shape 120x160x4"):
        tracker.init(np.zeros((120, 160, 4), np.uint8), (10, 10, 20, 20))
    with pytest.raises(ValueError, match="got shape 160"):
        tracker.init(np.zeros((160,), np.uint8), (10, 10, 20, 20))
    with pytest.raises(ValueError, match="must be a numpy uint8 array .* got list"):
        tracker.init([[1, 2], [3, 4]], (0, 0, 1, 1))
    with pytest.raises(ValueError, match="the frame is empty"):
        tracker.init(np.zeros((0, 10), np.uint8), (0, 0, 1, 1))


def boxes(tracker_name, frames, box):
    tracker = tmtrack.create(tracker_name)
    tracker.init(frames[0], box)
    return [tracker.update(f).box for f in frames[1:]]


def test_non_contiguous_frames_give_the_same_boxes_as_contiguous_ones():
    scene, frames = scene_frames("ground", frames=6)
    box = scene.truth(1)["box"]
    expected = boxes("rtm", frames, box)
    # a column slice (rows packed, wrapped without a copy), a channel-reversed view (copied), a transposed copy
    wide = [np.concatenate([f, np.zeros_like(f)], axis=1)[:, :160] for f in frames]
    assert not wide[0].flags["C_CONTIGUOUS"]
    assert boxes("rtm", wide, box) == expected
    fortran = [np.asfortranarray(f) for f in frames]
    assert not fortran[0].flags["C_CONTIGUOUS"]
    assert boxes("rtm", fortran, box) == expected
    every_other = [np.repeat(f, 2, axis=1)[:, ::2] for f in frames]
    assert boxes("rtm", every_other, box) == expected


def test_grey_frames_as_h_w_and_h_w_1_agree():
    scene, frames = scene_frames(frames=4)
    box = scene.truth(1)["box"]
    assert boxes("dtm", [f[:, :, None] for f in frames], box) == boxes("dtm", frames, box)


def test_metrics_score_boxes():
    truth = [(10, 10, 20, 20), (12, 10, 20, 20), (14, 10, 20, 20)]
    assert tmtrack.score(truth, truth)["mean_iou"] == pytest.approx(1.0)
    s = tmtrack.score([truth[0], None, (100, 100, 20, 20)], truth)
    assert s["frames_scored"] == 3
    assert s["precision20"] == pytest.approx(1 / 3)
    assert tmtrack.iou((0, 0, 10, 10), (5, 0, 10, 10)) == pytest.approx(1 / 3)
    with pytest.raises(ValueError, match="2 result boxes but 3 truth boxes"):
        tmtrack.score(truth[:2], truth)


def test_status_scores_by_hand():
    truth = [(10, 10, 20, 20)] * 5 + [None]
    results = [(10, 10, 20, 20), (10, 10, 20, 20), (60, 60, 20, 20), None, (10, 10, 20, 20), (10, 10, 20, 20)]
    statuses = ["tracking", "tracking", "tracking", "lost", "coasting", "reacquired"]
    scores = [1.0, 0.9, 0.4, float("nan"), 0.2, 0.5]
    s = tmtrack.score_status(results, statuses, scores, truth)
    # Frames 2..6: claims on frames 2 (IoU 1) and 3 (IoU 0: false); frame 6 is claimed without truth.
    assert (s["claimed_frames"], s["false_claims"]) == (2, 1)
    assert s["false_claim_rate"] == pytest.approx(0.5)
    # Unclaimed: frame 4 (no box) and frame 5 (coasting on the target: missed).
    assert (s["unclaimed_frames"], s["missed_frames"]) == (2, 1)
    # τ = 0.9: one prediction, IoU 1, 4 visible frames: Pr 1, Re 0.25, F 0.4 (τ = 0.5 adds an IoU 0 one: F 1/3).
    assert s["lt_threshold"] == pytest.approx(0.9)
    assert s["lt_f"] == pytest.approx(0.4)
    with pytest.raises(ValueError, match="status 'ok' of frame 2"):
        tmtrack.score_status(results, ["tracking", "ok"] + statuses[2:], scores, truth)


def test_bearing_angles_of_the_paper_camera():
    cam = tmtrack.Camera.from_sensor()
    assert cam.size == (1280, 960)
    alpha, beta = cam.bearing(640.0, 480.0)
    assert alpha == pytest.approx(0.0, abs=1e-12) and beta == pytest.approx(0.0, abs=1e-12)
    alpha, _ = cam.bearing(640.0 + cam.fx, 480.0)
    assert alpha == pytest.approx(math.pi / 4)
    assert cam.pixel(*cam.bearing(100.0, 200.0)) == pytest.approx((100.0, 200.0))
    with pytest.raises(ValueError, match="focal_mm"):
        tmtrack.Camera.from_sensor({"focal_mm": -1})


def test_one_pd_step_with_dead_zone():
    pd = tmtrack.PdController({"kp": 100.0, "kd": 0.0, "dead_zone_rad": 0.01, "max_force_n": 50.0})
    assert pd.update(0.005) == 0.0  # inside the dead zone
    assert pd.update(0.1) != 0.0
    assert pd.update(float("nan")) == 0.0
    with pytest.raises(ValueError, match="pd.kp must be"):
        tmtrack.PdController({"kp": -1.0})


def test_synthetic_scenes_render_with_truth():
    scene = tmtrack.make_scene("ground", frames=3, size=(160, 120), seed=2)
    frame = scene.render(1)
    assert frame.shape == (120, 160, 3) and frame.dtype == np.uint8
    assert scene.truth(1)["distance_m"] > 0
    sat = tmtrack.make_scene("satellite", frames=3, size=(160, 120), condition="noise")
    assert sat.render(2).shape == (120, 160)
    assert np.array_equal(sat.render(2), sat.render(2))
    with pytest.raises(KeyError, match="unknown scene 'moon'"):
        tmtrack.make_scene("moon")
    with pytest.raises(RuntimeError, match=r"scene frame 99 is outside \[1, 3\]"):
        sat.truth(99)


def test_two_threads_track_at_once_and_agree():
    """update releases the GIL; each tracker has its own lock, so threads never share one unsafely."""
    import threading
    scene, frames = scene_frames(frames=8)
    box = scene.truth(1)["box"]
    results = {}

    def run(name):
        results[name] = boxes("dtm", frames, box)

    threads = [threading.Thread(target=run, args=(n,)) for n in ("a", "b")]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results["a"] == results["b"] == boxes("dtm", frames, box)


def test_numpy_scalars_as_parameter_values():
    tracker = tmtrack.create("rtm", params={"window_scale": np.float32(3.0), "lost_after_frames": np.int64(4),
                                            "colour": np.bool_(False)})
    p = tracker.params()
    assert p["window_scale"] == 3.0 and p["lost_after_frames"] == 4 and p["colour"] is False


def test_a_signed_byte_array_is_not_taken_for_uint8():
    with pytest.raises(ValueError, match="got dtype int8"):
        tmtrack.create("tm").init(np.zeros((120, 160), np.int8), (10, 10, 20, 20))


def test_params_with_overrides_are_validated():
    fields = {f["name"]: f["default"] for f in tmtrack.params("pd", {"kp": 50})}
    assert fields["kp"] == 50.0
    with pytest.raises(ValueError, match="pd.kp must be >= 0, got -1"):
        tmtrack.params("pd", {"kp": -1})
    assert repr(tmtrack.create("tm")) == "tmtrack.Tracker('tm')"


def test_read_only_and_broadcast_frames():
    scene, frames = scene_frames(frames=4)
    box = scene.truth(1)["box"]
    expected = boxes("dtm", frames, box)
    read_only = [f.copy() for f in frames]
    for f in read_only:
        f.setflags(write=False)
    assert boxes("dtm", read_only, box) == expected
    flat = np.broadcast_to(np.uint8(40), (120, 160))  # zero strides: copied, then tracked like any frame
    t = tmtrack.create("tm")
    t.init(frames[0], box)
    assert t.update(flat).status in ("tracking", "lost")

"""Python and the CLI give identical boxes on the same sequence; frames from cv2 (imread, VideoCapture) work."""
import pathlib
import subprocess

import cv2
import numpy as np
import pytest

import tmtrack


def otb_value(v):
    """A box value as the CLI's results file prints it (four decimals, trailing zeros trimmed)."""
    text = "%.4f" % v
    text = text.rstrip("0").rstrip(".") if "." in text else text
    return "0" if text == "-0" else text


def otb_line(box):
    if box is None:
        return None
    x, y, w, h = box
    return ",".join(otb_value(v) for v in (x + 1, y + 1, w, h))


def cli_lines(cli, source, tracker, out):
    subprocess.run([cli, "track", str(source), "-t", tracker, "-o", str(out), "-q"], check=True, capture_output=True)
    return out.read_text().splitlines()


@pytest.mark.parametrize("tracker", ["dtm", "rtm", "csrt"])
@pytest.mark.parametrize("scene", ["otb_folder", "ground_folder"])
def test_python_and_cli_give_identical_boxes(cli, tracker, scene, request, tmp_path):
    folder = request.getfixturevalue(scene)
    expected = cli_lines(cli, folder, tracker, tmp_path / "r.txt")
    seq = tmtrack.open_sequence(str(folder))
    images = sorted((folder / "img").glob("*.jpg"))
    frames = [cv2.imread(str(p)) for p in images]  # BGR, as the library decodes them
    t = tmtrack.create(tracker)
    t.init(frames[0], seq.groundtruth[0])
    got = [otb_line(seq.groundtruth[0])] + [otb_line(t.update(f).box) for f in frames[1:]]
    assert len(expected) == len(got) == 20
    for i, (e, g) in enumerate(zip(expected, got), start=1):
        if g is None:
            assert e.startswith("nan") or e.startswith("0,0,0,0"), (i, e)
        else:
            assert e == g, f"frame {i}: CLI {e}, Python {g}"


def test_sequence_reader_frames_equal_cv2_imread(otb_folder):
    seq = tmtrack.open_sequence(str(otb_folder))
    assert seq.kind == "otb_folder" and seq.frame_count == 20 and len(seq.groundtruth) == 20
    images = sorted((otb_folder / "img").glob("*.jpg"))
    for frame, path in zip(seq, images):
        assert np.array_equal(frame, cv2.imread(str(path)))


def test_synthetic_source_through_open_sequence(cli, tmp_path):
    source = "synth:satellite?frames=12&size=160x120"
    seq = tmtrack.open_sequence(source)
    assert seq.kind == "synthetic"
    frames = list(seq)
    assert len(frames) == 12
    expected = cli_lines(cli, source, "rtm", tmp_path / "r.txt")
    t = tmtrack.create("rtm")
    t.init(frames[0], seq.groundtruth[0])
    got = [otb_line(seq.groundtruth[0])] + [otb_line(t.update(f).box) for f in frames[1:]]
    assert got == expected


def test_frames_from_cv2_videocapture(cli, otb_folder, tmp_path):
    video = tmp_path / "sat.avi"
    images = sorted((otb_folder / "img").glob("*.jpg"))
    writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"MJPG"), 10.0, (160, 120), True)
    for p in images:
        writer.write(cv2.imread(str(p)))
    writer.release()
    gt = (otb_folder / "groundtruth_rect.txt").read_text().splitlines()[0].split(",")
    box = (float(gt[0]) - 1, float(gt[1]) - 1, float(gt[2]), float(gt[3]))

    capture = cv2.VideoCapture(str(video))
    ok, frame = capture.read()
    assert ok and frame.shape == (120, 160, 3) and frame.dtype == np.uint8
    t = tmtrack.create("dtm")
    t.init(frame, box)
    got = [otb_line(box)]
    while True:
        ok, frame = capture.read()
        if not ok:
            break
        r = t.update(frame)
        assert r.ok, r
        got.append(otb_line(r.box))
    assert len(got) == 20
    # the CLI reads the same video through OpenCV too
    subprocess.run([cli, "track", str(video), "-t", "dtm", "-b", ",".join(str(v) for v in box), "-o",
                    str(tmp_path / "v.txt"), "-q"], check=True, capture_output=True)
    assert (tmp_path / "v.txt").read_text().splitlines() == got

    seq = tmtrack.open_sequence(str(video))
    assert seq.kind == "video" and seq.fps == pytest.approx(10.0)


def test_image_folder_and_a_missing_source(otb_folder, tmp_path):
    seq = tmtrack.open_sequence(str(otb_folder / "img"))
    assert seq.kind == "image_folder" and seq.groundtruth == [] and seq.frame_count == 20
    first = seq.read()
    assert first.shape == (120, 160, 3) and first.dtype == np.uint8
    with pytest.raises(RuntimeError, match=str(tmp_path / "nowhere")):
        tmtrack.open_sequence(str(tmp_path / "nowhere"))

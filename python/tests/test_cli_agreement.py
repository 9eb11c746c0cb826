"""Python and the CLI give identical boxes on the same sequence; frames from cv2 (imread, VideoCapture) work; a
damaged frame is warned about and left out, as the CLI warns and goes on."""
import pathlib
import shutil
import subprocess
import warnings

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


def test_a_damaged_frame_is_left_out_with_a_warning_and_the_sequence_goes_on(cli, otb_folder, tmp_path):
    folder = tmp_path / "damaged"
    shutil.copytree(otb_folder, folder)
    cut = folder / "img" / "0005.jpg"
    data = cut.read_bytes()
    cut.write_bytes(data[: len(data) // 2])  # a JPEG cut short: a frame the library cannot decode
    images = sorted((folder / "img").glob("*.jpg"))

    seq = tmtrack.open_sequence(str(folder))
    got = []
    with pytest.warns(tmtrack.DamagedFrameWarning) as caught:
        for frame in seq:
            got.append((seq.index, frame))
    messages = [str(w.message) for w in caught if issubclass(w.category, tmtrack.DamagedFrameWarning)]
    assert messages == ["frame 5 (0005.jpg): '%s' is a truncated JPEG (its data stops before the end-of-image "
                        "marker); left out, the sequence goes on" % cut], messages
    assert issubclass(tmtrack.DamagedFrameWarning, RuntimeWarning)
    # Every other frame, each at its own place in the sequence (and in groundtruth), decoded as cv2 decodes it.
    assert [i for i, _ in got] == [i for i in range(20) if i != 4]
    for i, frame in got:
        assert np.array_equal(frame, cv2.imread(str(images[i])))

    # The CLI warns about the same frame and goes on.
    r = subprocess.run([cli, "track", str(folder), "-t", "tm", "-o", str(tmp_path / "r.txt")], capture_output=True,
                       text=True)
    assert r.returncode == 0 and "frame 5 (0005.jpg): '%s' is a truncated JPEG" % cut in r.stdout + r.stderr, \
        r.stdout + r.stderr
    assert len((tmp_path / "r.txt").read_text().splitlines()) == 20

    # read() does the same; and the warnings filter turns the warning into an error that stops the loop.
    seq = tmtrack.open_sequence(str(folder))
    positions = []
    with pytest.warns(tmtrack.DamagedFrameWarning):
        while seq.read() is not None:
            positions.append(seq.index)
    assert positions == [i for i in range(20) if i != 4]
    seq = tmtrack.open_sequence(str(folder))
    with warnings.catch_warnings():
        warnings.simplefilter("error", tmtrack.DamagedFrameWarning)
        with pytest.raises(tmtrack.DamagedFrameWarning, match="0005.jpg"):
            for _ in seq:
                pass
    assert seq.index == 3

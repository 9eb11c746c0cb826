"""scripts/dtm_thresholds.py: every frame after the first is counted once, under the term that set dtm's spread, and
bad input is a one-line error."""
import re
import pathlib
import shutil
import subprocess
import sys

SCRIPT = pathlib.Path(__file__).resolve().parents[2] / "scripts" / "dtm_thresholds.py"


def run(*args):
    # The module is found through PYTHONPATH, which CTest sets to build/python.
    return subprocess.run([sys.executable, str(SCRIPT), *map(str, args)], capture_output=True, text=True)


def test_every_frame_is_counted_under_one_term(otb_folder, tmp_path):
    dataset = tmp_path / "data"
    dataset.mkdir()
    shutil.copytree(otb_folder, dataset / "sat")
    done = run(dataset)
    assert done.returncode == 0, done.stderr
    row = next(line for line in done.stdout.splitlines() if line.startswith("sat "))
    counts = [int(v) for v in re.findall(r"(\d+)\s+\d+ %", row)]
    assert len(counts) == 4 and sum(counts) == 19  # 20 frames, the first one starts the track
    assert counts[3] == 5  # the first 5 tracking frames: not calibrated yet
    total = next(line for line in done.stdout.splitlines() if line.startswith("all frames"))
    assert [int(v) for v in re.findall(r"(\d+)\s+\d+ %", total)] == counts


def test_bad_input_is_a_clear_error(otb_folder, tmp_path):
    done = run(tmp_path)
    assert done.returncode != 0 and "no OTB-layout sequence" in done.stderr
    shutil.copytree(otb_folder, tmp_path / "sat")
    done = run(tmp_path, "--set", "dtm.nosuch=1")
    assert done.returncode != 0 and "unknown parameter 'dtm.nosuch'" in done.stderr and "Traceback" not in done.stderr
    (tmp_path / "sat" / "groundtruth_rect.txt").write_text("1,2,x,4\n")
    done = run(tmp_path)
    assert done.returncode != 0 and "sequence" in done.stderr and "Traceback" not in done.stderr

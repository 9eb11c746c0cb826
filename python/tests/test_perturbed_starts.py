"""scripts/perturbed_starts.py: every start is run, the printed means are those of the per-start AUCs, and the
start boxes are the ground truth's first box (0-based) moved by one pixel."""
import json
import pathlib
import shutil
import subprocess
import sys

SCRIPT = pathlib.Path(__file__).resolve().parents[2] / "scripts" / "perturbed_starts.py"


def test_five_starts_per_sequence_and_their_means(cli, otb_folder, tmp_path):
    dataset = tmp_path / "data"
    dataset.mkdir()
    shutil.copytree(otb_folder, dataset / "sat")
    out = tmp_path / "starts.json"
    done = subprocess.run([sys.executable, str(SCRIPT), str(dataset), "-t", "tm", "-j", "2", "--tmtrack", cli,
                           "--json", str(out)], check=True, capture_output=True, text=True)
    result = json.loads(out.read_text())
    aucs = result["auc"]["sat"]
    assert len(aucs) == 5 and all(0.0 <= a <= 1.0 for a in aucs)
    assert [tuple(s) for s in result["starts"]] == [(0, 0), (-1, 0), (1, 0), (0, -1), (0, 1)]
    assert f"mean of the per-sequence means: {sum(aucs) / 5:.3f}" in done.stdout
    # The unshifted start is the ground truth's first box: its AUC is the one `tmtrack track` scores.
    single = tmp_path / "one.json"
    subprocess.run([cli, "track", str(dataset / "sat"), "-t", "tm", "-q", "--json", str(single)], check=True,
                   capture_output=True)
    assert abs(json.loads(single.read_text())["auc"] - aucs[0]) < 1e-12


def test_a_folder_without_sequences_is_an_error(tmp_path):
    done = subprocess.run([sys.executable, str(SCRIPT), str(tmp_path)], capture_output=True, text=True)
    assert done.returncode != 0
    assert "no OTB sequence" in done.stderr


def test_thirteen_and_sre_starts(cli, otb_folder, tmp_path):
    import importlib.util
    spec = importlib.util.spec_from_file_location("perturbed_starts", SCRIPT)
    ps = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ps)
    assert len(ps.STARTS["13"]) == 13 and len(set(ps.STARTS["13"])) == 13
    assert len(ps.STARTS["sre"]) == 12
    box = (10.0, 20.0, 40.0, 30.0)  # centre (30, 35)
    assert ps.start_box(box, (2, -1)) == (12.0, 19.0, 40.0, 30.0)
    x, y, w, h = ps.start_box(box, (0.1, -0.1, 1.0))  # the centre moved by 10 % of the size
    assert (x + w / 2, y + h / 2, w, h) == (34.0, 32.0, 40.0, 30.0)
    x, y, w, h = ps.start_box(box, (0.0, 0.0, 0.8))  # scaled about the centre
    assert abs(x + w / 2 - 30.0) < 1e-12 and abs(y + h / 2 - 35.0) < 1e-12 and (w, h) == (32.0, 24.0)
    dataset = tmp_path / "data"
    dataset.mkdir()
    shutil.copytree(otb_folder, dataset / "sat")
    out = tmp_path / "sre.json"
    subprocess.run([sys.executable, str(SCRIPT), str(dataset), "-t", "tm", "-j", "2", "--starts", "sre",
                    "--tmtrack", cli, "--json", str(out)], check=True, capture_output=True, text=True)
    result = json.loads(out.read_text())
    assert len(result["auc"]["sat"]) == 12 and len(result["starts"]) == 12

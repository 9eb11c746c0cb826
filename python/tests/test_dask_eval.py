"""`tmtrack eval --scheduler` on a real Dask cluster of this machine: a scheduler and two workers as processes
(localhost, free ports, one thread each), 4 sequences x 2 trackers, one worker killed (SIGKILL) while it runs a task.
The result files must be byte-identical to a local `tmtrack eval` of the same data (the per-frame times excepted:
they are measured), and summary.json must give the same figures.

No timing assertions: every wait is for an event (a log line, a file, a process exit) with a generous timeout.
Every process started here dies with the test (its own session, killed in a finalizer; PR_SET_PDEATHSIG should the
test process itself be killed)."""
import ctypes
import json
import os
import pathlib
import signal
import subprocess
import sys
import time

import pytest

try:
    import distributed  # noqa: F401  (the workers and the driver need it; the test checks it is there)
except ImportError as e:  # make deps installs it: a missing one is a broken setup, not a reason to skip
    pytest.fail("the Dask tests need python3-dask python3-distributed (make deps): %s" % e, pytrace=False)

import tmtrack  # noqa: E402  (the module from build/python, for the keys)

TRACKERS = ["dtm", "tm"]
WAIT = 120.0  # seconds: generous, for a loaded 2-core machine


def _die_with_parent():
    os.setsid()
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG


class Processes:
    """Processes started by a test, each in its own session; stop() kills whatever is left of their groups."""

    def __init__(self):
        self.started = []

    def start(self, args, log, **kwargs):
        f = open(log, "wb")
        p = subprocess.Popen(args, stdout=f, stderr=subprocess.STDOUT, preexec_fn=_die_with_parent, **kwargs)
        f.close()
        self.started.append(p)
        return p

    def stop(self):
        for p in self.started:
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                pass


@pytest.fixture
def processes():
    procs = Processes()
    yield procs
    procs.stop()


def wait_for(what, predicate, timeout=WAIT):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.05)
    pytest.fail("timed out after %g s waiting for %s" % (timeout, what))


@pytest.fixture(scope="module")
def dataset(cli, tmp_path_factory):
    """Four small OTB-layout synthetic sequences (30 frames, 320x240): a task takes a fraction of a second. The
    worker is killed once it prints that a task started; whether the task is still running then or has finished and
    holds its reply, Dask runs it again on the other worker (a lost worker's unfinished and in-memory tasks are
    rescheduled), which the test checks."""
    root = tmp_path_factory.mktemp("dask_data")
    for i, kind in enumerate(["satellite", "ground", "satellite", "ground"]):
        subprocess.run([cli, "synth", kind, str(root / ("seq%d_%s" % (i, kind))), "--frames", "30", "--size",
                        "320x240", "--seed", str(11 + i)], check=True, capture_output=True)
    return root


def frames_without_times(path):
    """A per-frame CSV without its measured columns (update_ms): everything else must be byte-identical."""
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    timed = [i for i, name in enumerate(header) if name.endswith("_ms")]
    return [",".join(v for i, v in enumerate(line.split(",")) if i not in timed) for line in lines]


def start_cluster(processes, tmp_path, names=("w1", "w2"), env=None):
    scheduler_file = tmp_path / "scheduler.json"
    processes.start(["dask-scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard", "--scheduler-file",
                     str(scheduler_file)], tmp_path / "scheduler.log", cwd=tmp_path, env=env)
    wait_for("the scheduler file", lambda: scheduler_file.exists() and scheduler_file.stat().st_size > 0)
    address = wait_for("the scheduler address", lambda: json.loads(scheduler_file.read_text()).get("address"))
    workers = {}
    for name in names:
        (tmp_path / name).mkdir()
        log = tmp_path / (name + ".log")
        workers[name] = (processes.start(
            ["dask-worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard", "--name", name,
             "--local-directory", str(tmp_path / name), "--death-timeout", "60"], log, cwd=tmp_path, env=env), log)
    for name, (_, log) in workers.items():
        wait_for("worker %s to register" % name, lambda log=log: b"Registered to" in log.read_bytes())
    return address, workers


def test_dask_eval_with_a_killed_worker_equals_a_local_eval(cli, dataset, tmp_path, processes):
    sequences = sorted(p.name for p in dataset.iterdir())
    assert len(sequences) == 4
    local = tmp_path / "local"
    subprocess.run([cli, "eval", str(dataset), "--trackers", ",".join(TRACKERS), "--out", str(local), "--jobs",
                    "1"], check=True, capture_output=True, timeout=300)

    address, workers = start_cluster(processes, tmp_path)
    dist = tmp_path / "dist"
    eval_log = tmp_path / "eval.log"
    run = processes.start([cli, "eval", str(dataset), "--trackers", ",".join(TRACKERS), "--out", str(dist),
                           "--scheduler", address], eval_log)

    # The first task to start: kill its worker while the task runs (the line is printed as the task begins).
    def started():
        for name, (_, log) in workers.items():
            for line in log.read_text(errors="replace").splitlines():
                if line.startswith("tmtrack-dask-task: start"):
                    return name, line
        return None

    killed, start_line = wait_for("a task to start on a worker", started)
    workers[killed][0].send_signal(signal.SIGKILL)
    assert workers[killed][0].wait(timeout=WAIT) == -signal.SIGKILL
    survivor = [n for n in workers if n != killed][0]

    try:
        code = run.wait(timeout=300)
    except subprocess.TimeoutExpired:
        pytest.fail("the distributed eval did not finish:\n" + eval_log.read_text(errors="replace"))
    output = eval_log.read_text(errors="replace")
    assert code == 0, output
    assert "0 failed" in output, output

    # The task of the killed worker ran again on the other one (Dask reschedules the tasks of a lost worker).
    task = start_line.split(" pid ")[0]
    survivor_log = workers[survivor][1].read_text(errors="replace")
    assert task + " pid" in survivor_log, (start_line, survivor_log)

    # Same keys, same files: boxes byte for byte, per-frame CSVs but for the measured time columns.
    for tracker in TRACKERS:
        key = tmtrack.result_key(tracker)
        local_dir, dist_dir = local / "results" / tracker / key, dist / "results" / tracker / key
        assert (dist_dir / "params.json").read_bytes() == (local_dir / "params.json").read_bytes()
        for seq in sequences:
            assert (dist_dir / (seq + ".txt")).read_bytes() == (local_dir / (seq + ".txt")).read_bytes(), (tracker,
                                                                                                          seq)
            assert frames_without_times(dist_dir / (seq + "_frames.csv")) == \
                frames_without_times(local_dir / (seq + "_frames.csv")), (tracker, seq)
            times = (dist_dir / (seq + "_time.txt")).read_text().splitlines()
            assert len(times) == len((local_dir / (seq + ".txt")).read_text().splitlines())
        # Finished files only: a killed task may leave a `.partial` temporary, which nothing reads.
        expected = {"params.json"} | {seq + kind for seq in sequences for kind in (".txt", "_time.txt", "_frames.csv")}
        assert {p.name for p in dist_dir.iterdir() if not p.name.endswith(".partial")} == expected

    # The same summary figures (accuracy; speed is measured, so it differs).
    a = json.loads((local / "summary.json").read_text())
    b = json.loads((dist / "summary.json").read_text())
    assert a["trackers"] == b["trackers"] == TRACKERS
    assert b["missing"] == [] and b["failed"] == []
    for tracker in TRACKERS:
        for figure in ["sequences", "auc", "precision20", "normalized_precision", "mean_iou", "result_lines",
                       "frames_scored", "success_curve", "precision_curve"]:
            assert a["overall"][tracker][figure] == b["overall"][tracker][figure], (tracker, figure)
    per = lambda s: [(r["tracker"], r["sequence"], r["auc"], r["precision20"], r["frames"]) for r in s["per_sequence"]]
    assert per(a) == per(b)
    assert [s["key"] for s in a["result_sets"]] == [s["key"] for s in b["result_sets"]]


def test_an_installed_cli_runs_the_driver_installed_beside_it_from_a_moved_prefix(dataset, tmp_path, processes):
    """`cmake --install` into a prefix, then the prefix moved elsewhere, and nothing of the build tree on any path
    (no PYTHONPATH, no TMTRACK_DASK_DRIVER): the installed binary finds the driver and the module installed beside
    it, relative to its own path, and the evaluation runs on the cluster. The driver it ran is named in its log; the
    build tree's, still on disk here, must not be the one."""
    build = os.environ.get("TMTRACK_BUILD_DIR")
    if not build or not pathlib.Path(build, "cmake_install.cmake").exists():
        pytest.fail("TMTRACK_BUILD_DIR must name the build tree (CTest sets it)")
    installed = tmp_path / "installed"
    subprocess.run(["cmake", "--install", build, "--prefix", str(installed)], check=True, capture_output=True,
                   timeout=300)
    prefix = tmp_path / "moved" / "prefix"
    prefix.parent.mkdir()
    installed.rename(prefix)
    driver = prefix / "lib" / ("python%d.%d" % sys.version_info[:2]) / "dist-packages" / "tmtrack_dask.py"
    assert driver.exists()

    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "TMTRACK_DASK_DRIVER", "TMTRACK_CLI")}
    data = tmp_path / "data"
    data.mkdir()
    first = sorted(dataset.iterdir())[0]
    (data / first.name).symlink_to(first)
    address, _ = start_cluster(processes, tmp_path, names=("w1",), env=env)
    out = tmp_path / "out"
    r = subprocess.run([str(prefix / "bin" / "tmtrack"), "eval", str(data), "--trackers", "tm", "--out", str(out),
                        "--scheduler", address], capture_output=True, text=True, timeout=300, env=env)
    log = r.stdout + r.stderr
    assert r.returncode == 0, log
    assert "on the Dask scheduler %s (%s)" % (address, driver.resolve()) in log, log
    summary = json.loads((out / "summary.json").read_text())
    assert summary["missing"] == [] and summary["failed"] == []
    assert summary["overall"]["tm"]["sequences"] == 1


def test_lost_scheduler_fails_clearly_and_the_same_command_resumes(cli, dataset, tmp_path, processes):
    # The Dask client gives up reconnecting after its connect timeout: 5 s here instead of 20.
    env = dict(os.environ, TMTRACK_DASK_CONNECT_TIMEOUT="5")
    first = tmp_path / "first"
    first.mkdir()
    address, workers = start_cluster(processes, first, names=("w1",))
    scheduler = processes.started[0]
    out = tmp_path / "out"
    command = [cli, "eval", str(dataset), "--trackers", ",".join(TRACKERS), "--out", str(out), "--scheduler"]
    run = processes.start(command + [address], tmp_path / "eval1.log", env=env)
    worker_log = workers["w1"][1]
    wait_for("a task to start", lambda: b"tmtrack-dask-task: start" in worker_log.read_bytes())
    scheduler.send_signal(signal.SIGKILL)
    assert run.wait(timeout=300) == 1
    output = (tmp_path / "eval1.log").read_text(errors="replace")
    assert "the connection to the Dask scheduler was lost mid-run" in output, output
    assert "run the same command again" in output, output

    # A new cluster; the same command: the pairs finished before the loss are kept, the others run.
    second = tmp_path / "second"
    second.mkdir()
    address, _ = start_cluster(processes, second, names=("w2",))
    r = subprocess.run(command + [address], capture_output=True, text=True, timeout=300, env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["missing"] == [] and summary["failed"] == []
    assert [summary["overall"][t]["sequences"] for t in TRACKERS] == [4, 4]
    import re
    ran, present = map(int, re.search(r"(\d+) runs, (\d+) already present", r.stdout + r.stderr).groups())
    # Every pair once: those finished before the loss (by the first worker, which may still finish the task it was
    # running) are present, the rest ran now.
    assert ran + present == 8, r.stdout + r.stderr


def test_unreadable_sequence_is_reported_and_the_rest_completes(cli, dataset, tmp_path, processes):
    data = tmp_path / "data"
    data.mkdir()
    for seq in sorted(dataset.iterdir())[:2]:
        (data / seq.name).symlink_to(seq)
    broken = data / "zz_broken"
    subprocess.run([cli, "synth", "satellite", str(broken), "--frames", "5", "--size", "160x120"], check=True,
                   capture_output=True)
    (broken / "img" / "0001.jpg").write_bytes(b"not a jpeg")
    address, _ = start_cluster(processes, tmp_path, names=("w1",))
    out = tmp_path / "out"
    r = subprocess.run([cli, "eval", str(data), "--trackers", "tm", "--out", str(out), "--scheduler", address],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 1, r.stdout + r.stderr  # a run failed, as a local eval says
    summary = json.loads((out / "summary.json").read_text())
    assert summary["missing"] == ["tm/zz_broken"]
    assert len(summary["failed"]) == 1 and "0001.jpg" in summary["failed"][0], summary["failed"]
    assert summary["overall"]["tm"]["sequences"] == 2
    assert "Failed runs" in (out / "summary.md").read_text()


def test_unreachable_scheduler_fails_with_a_clear_message(cli, dataset, tmp_path):
    # A port nothing listens on: bind one, close it.
    import socket
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    env = dict(os.environ, TMTRACK_DASK_CONNECT_TIMEOUT="3")
    r = subprocess.run([cli, "eval", str(dataset), "--trackers", "tm", "--out", str(tmp_path / "out"), "--scheduler",
                        "tcp://127.0.0.1:%d" % port], capture_output=True, text=True, timeout=120, env=env)
    assert r.returncode != 0
    message = r.stdout + r.stderr
    assert "cannot reach the Dask scheduler" in message and "tcp://127.0.0.1:%d" % port in message, message
    assert "dask-scheduler" in message, message
    assert not list((tmp_path / "out").glob("results/tm/*/*.txt"))


def test_missing_dask_names_the_debian_packages(cli, dataset, tmp_path):
    # An interpreter that cannot import distributed: the system one with its site packages switched off and only an
    # empty folder on its path... is still the system one; instead, shadow the module with one that fails to import.
    shadow = tmp_path / "shadow"
    shadow.mkdir()
    (shadow / "distributed.py").write_text("raise ImportError('No module named distributed (shadowed by a test)')\n")
    env = dict(os.environ, PYTHONPATH=str(shadow))
    r = subprocess.run([cli, "eval", str(dataset), "--trackers", "tm", "--out", str(tmp_path / "out"), "--scheduler",
                        "tcp://127.0.0.1:1"], capture_output=True, text=True, timeout=120, env=env)
    assert r.returncode != 0
    assert "python3-dask python3-distributed" in r.stdout + r.stderr, r.stdout + r.stderr


def test_a_connection_closed_while_waiting_is_the_lost_scheduler(tmp_path, monkeypatch, capsys):
    """Whether a killed scheduler shows as a cancelled future or as a closed connection inside `distributed.wait`
    is a race (both happened on this machine); the driver must report both as the lost scheduler. The closed
    connection, made certain here: a client whose wait raises Dask's CommClosedError."""
    import distributed
    from distributed.comm.core import CommClosedError

    import tmtrack_dask

    class Future:
        status = "pending"

    class Client:
        status = "running"

        def __init__(self, address, timeout):
            pass

        def scheduler_info(self):
            return {"workers": {"w1": {}}}

        def submit(self, *args, **kwargs):
            return Future()

        def cancel(self, futures):
            pass

        def close(self, timeout):
            pass

    def wait(*args, **kwargs):
        raise CommClosedError("in <TCP (closed) ConnectionPool.gather>: ConnectionResetError: [Errno 104]")

    monkeypatch.setattr(tmtrack_dask, "die_with_parent", lambda: None)  # this is pytest's process
    monkeypatch.setattr(distributed, "Client", Client)
    monkeypatch.setattr(distributed, "wait", wait)
    request = tmp_path / "request.json"
    task = {"tracker": "tm", "key": "k", "label": "tm", "overrides": {}, "sequence": "s", "sequence_dir": "d"}
    request.write_text(json.dumps({"scheduler": "tcp://127.0.0.1:1", "module_dir": str(tmp_path),
                                   "out": str(tmp_path), "tasks": [task, task]}))
    assert tmtrack_dask.main(["tmtrack_dask.py", str(request)]) == 3
    line = [x for x in capsys.readouterr().out.splitlines() if x.startswith(tmtrack_dask.REPLY_TAG)][-1]
    error = json.loads(line[len(tmtrack_dask.REPLY_TAG):])["error"]
    assert "the connection to the Dask scheduler was lost mid-run (0 of 2 tasks done here)" in error, error

#!/usr/bin/python3
"""The distributed half of `tmtrack eval DATASET --scheduler tcp://HOST:PORT`: runs its tasks on a Dask cluster.

The CLI decides what to run (the result sets, their keys, the pairs without results), writes a request file and
runs this driver on it; once the driver is done, the CLI scores every result file present with the same code as a
local evaluation. One Dask task per (tracker, parameter key, sequence): the task runs the tracker through the Python
module `tmtrack` (`tmtrack.eval_task`, the C++ function a local eval calls), which reads the sequence from its path
(the workers see the dataset and the output folder at the same paths as this machine) and writes the result files
atomically (temporary file + rename, the boxes file last). Only the task description (~300 bytes) and a small reply
travel through the scheduler; never frames or result files.

    /usr/bin/python3 tmtrack_dask.py REQUEST.json

REQUEST.json: {"scheduler": "tcp://HOST:PORT", "module_dir": DIR of the module tmtrack, "out": OUT,
               "tasks": [{"tracker", "key", "label", "overrides": {field: value}, "sequence", "sequence_dir"}]}
Progress goes to stderr; the reply is one stdout line `tmtrack-dask-reply: {JSON}` with "ran", "failed" (label,
sequence, error), "result_bytes", "seconds" and "error" (null, or why the whole run stopped: Dask missing, the
scheduler unreachable or lost). Exit status: 0 when the tasks ran (some may have failed: see "failed"), 2 when Dask
is missing, 3 when the scheduler cannot be reached or is lost, 4 when interrupted.

Environment: TMTRACK_DASK_CONNECT_TIMEOUT (seconds to reach the scheduler, default 20), TMTRACK_DASK_LOST_TIMEOUT
(seconds without the scheduler before giving up, default 30).
"""

import json
import os
import sys
import time
from concurrent.futures import CancelledError

REPLY_TAG = "tmtrack-dask-reply: "


def log(message):
    print("tmtrack-dask: " + message, file=sys.stderr, flush=True)


def reply(**fields):
    fields.setdefault("error", None)
    print(REPLY_TAG + json.dumps(fields), flush=True)


def lost_message(scheduler, done, total):
    return ("--scheduler %s: the connection to the Dask scheduler was lost mid-run (%d of %d tasks done here); "
            "finished pairs are kept: check that the scheduler runs there and has workers, then run the same command "
            "again to resume" % (
                scheduler, done, total))


def run_task(module_dir, out, task):
    """One (tracker, key, sequence) on a worker: the tracker run and its result files, by the C++ code of eval."""
    # Imports inside: this function is shipped by value to the workers, which need neither this file nor the module
    # on their path beforehand, only `module_dir` at the same place.
    import os
    import sys
    import time

    if module_dir not in sys.path:
        sys.path.insert(0, module_dir)
    import tmtrack

    # A line a watcher (the test of tests/test_dask_eval.py) waits for before killing this worker mid-task.
    print("tmtrack-dask-task: start %s on %s pid %d" % (task["label"], task["sequence"], os.getpid()),
          file=sys.stderr, flush=True)
    start = time.perf_counter()
    key = tmtrack.eval_task(task["sequence_dir"], task["sequence"], task["tracker"], task["overrides"], out,
                            task["key"])
    seconds = time.perf_counter() - start
    folder = os.path.join(out, "results", task["tracker"], key)
    names = [task["sequence"] + ".txt", task["sequence"] + "_time.txt", task["sequence"] + "_frames.csv"]
    written = sum(os.path.getsize(os.path.join(folder, n)) for n in names)
    return {"label": task["label"], "sequence": task["sequence"], "seconds": seconds, "result_bytes": written,
            "worker_pid": os.getpid()}


def die_with_parent():
    """On Linux, end with the CLI that started this driver (killed, crashed): no driver left submitting tasks."""
    try:
        import ctypes
        import signal
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):  # not Linux / glibc: the driver ends when its tasks are done
        pass


def main(argv):
    die_with_parent()
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    with open(argv[1], encoding="utf-8") as f:
        request = json.load(f)
    scheduler = request["scheduler"]
    tasks = request["tasks"]
    try:
        import distributed
        from distributed import Client
    except ImportError as e:
        reply(error="--scheduler needs Dask, and the Python modules dask and distributed do not import (%s); "
                    "install the Debian packages python3-dask python3-distributed "
                    "(sudo apt-get install python3-dask python3-distributed), or run without --scheduler" % e)
        return 2

    connect_timeout = float(os.environ.get("TMTRACK_DASK_CONNECT_TIMEOUT", "20"))
    lost_timeout = float(os.environ.get("TMTRACK_DASK_LOST_TIMEOUT", "30"))
    started = time.perf_counter()
    try:
        client = Client(scheduler, timeout=connect_timeout)
    except (OSError, TimeoutError, ValueError) as e:
        reply(error="--scheduler %s: cannot reach the Dask scheduler there within %g s (%s); start one "
                    "(`dask-scheduler --port PORT`) and workers (`dask-worker %s`), check the address, or run "
                    "without --scheduler" % (scheduler, connect_timeout, str(e).splitlines()[0] if str(e) else
                                            type(e).__name__, scheduler))
        return 3

    ran, failed, result_bytes = 0, [], 0
    futures = {}
    try:
        workers = len(client.scheduler_info().get("workers", {}))
        log("%d tasks on %s (%d workers now)" % (len(tasks), scheduler, workers))
        if workers == 0:
            log("no worker is connected yet: the tasks wait for one (`dask-worker %s`)" % scheduler)
        for task in tasks:
            # pure=False: a fresh key per submission, so a task of an earlier, aborted run is never taken for done.
            future = client.submit(run_task, request["module_dir"], request["out"], task, pure=False)
            futures[future] = task
        pending = set(futures)
        lost_since = None
        while pending:
            try:
                done, pending = distributed.wait(pending, timeout=1.0, return_when="FIRST_COMPLETED")
            except TimeoutError:  # none finished within the second: check on the scheduler, wait again
                done = set()
            except CancelledError:  # the client gave up reconnecting: the scheduler (and its tasks) are gone
                reply(ran=ran, failed=failed, result_bytes=result_bytes, seconds=time.perf_counter() - started,
                      error=lost_message(scheduler, ran + len(failed), len(tasks)))
                return 3
            for future in done:
                task = futures[future]
                if future.status == "finished":
                    r = future.result()
                    ran += 1
                    result_bytes += r["result_bytes"]
                    log("%d/%d: %s on %s done in %.2f s (worker pid %d)" % (
                        ran + len(failed), len(tasks), r["label"], r["sequence"], r["seconds"], r["worker_pid"]))
                elif future.status == "error":
                    e = future.exception()
                    failed.append({"label": task["label"], "sequence": task["sequence"],
                                   "error": "%s: %s" % (type(e).__name__, e)})
                    log("%d/%d: %s on %s failed: %s" % (ran + len(failed), len(tasks), task["label"],
                                                        task["sequence"], e))
                else:  # cancelled or lost: the scheduler forgot it (it went away)
                    pending.add(future)
            if client.status == "running" and not any(f.status in ("cancelled", "lost") for f in pending):
                lost_since = None
                continue
            lost_since = lost_since or time.perf_counter()
            if time.perf_counter() - lost_since > lost_timeout:
                reply(ran=ran, failed=failed, result_bytes=result_bytes, seconds=time.perf_counter() - started,
                      error=lost_message(scheduler, ran + len(failed), len(tasks)))
                return 3
    except KeyboardInterrupt:
        reply(ran=ran, failed=failed, result_bytes=result_bytes, seconds=time.perf_counter() - started,
              error="interrupted")
        return 4
    except OSError as e:  # Dask's CommClosedError and the socket errors under it: the scheduler went away mid-call
        log("the scheduler's connection closed: %s: %s" % (type(e).__name__, e))
        reply(ran=ran, failed=failed, result_bytes=result_bytes, seconds=time.perf_counter() - started,
              error=lost_message(scheduler, ran + len(failed), len(tasks)))
        return 3
    except Exception as e:  # anything else from Dask: say what, keep what finished
        reply(ran=ran, failed=failed, result_bytes=result_bytes, seconds=time.perf_counter() - started,
              error="--scheduler %s: the Dask run stopped: %s: %s; finished pairs are kept, run the same command "
                    "again" % (scheduler, type(e).__name__, e))
        return 3
    finally:
        try:
            client.cancel(list(futures))
            client.close(timeout=5)
        except Exception:  # closing a client whose scheduler is gone: nothing left to release
            pass
    seconds = time.perf_counter() - started
    log("%d ran, %d failed, %d bytes of results, %.2f s" % (ran, len(failed), result_bytes, seconds))
    reply(ran=ran, failed=failed, result_bytes=result_bytes, seconds=seconds)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

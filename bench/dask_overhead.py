"""The Dask scheduler's cost per task, the bound it puts on `tmtrack eval --scheduler` (docs/distributed.md).

Starts (or joins, with --scheduler) a cluster, then submits N no-op tasks shaped like eval's (the same task
description: tracker, key, overrides, sequence paths; the reply of a finished task) and times them from submit to
the last result. Reports tasks per second, the wall time per task and the pickled sizes of the description and the
reply: what a task moves through the scheduler (frames and result files never do: they stay on the shared disk).

Usage: /usr/bin/python3 bench/dask_overhead.py [--tasks 2000] [--workers 2] [--scheduler tcp://HOST:PORT]
"""
import argparse
import pickle
import time


def noop(module_dir, out, task):
    return {"label": task["label"], "sequence": task["sequence"], "seconds": 0.0, "result_bytes": 0,
            "worker_pid": 0}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tasks", type=int, default=2000)
    ap.add_argument("--workers", type=int, default=2, help="local worker processes (without --scheduler)")
    ap.add_argument("--scheduler", help="an existing scheduler instead of a LocalCluster")
    args = ap.parse_args()

    from distributed import Client, LocalCluster, wait

    cluster = None
    if args.scheduler:
        client = Client(args.scheduler)
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
    task = {"tracker": "dtm", "key": "0123456789ab", "label": "dtm@0123456789ab",
            "overrides": {"verify": "false", "window_scale": "3"}, "sequence": "OTB_MountainBike",
            "sequence_dir": "/work/shared/datasets/OTB_MountainBike"}
    reply = noop("/work/wt-dask/build/python", "/work/out/eval", task)
    print("task description %d bytes pickled, reply %d bytes pickled" % (len(pickle.dumps(task)),
                                                                         len(pickle.dumps(reply))))
    # Warm-up: workers import, the function is shipped once.
    wait([client.submit(noop, "", "", task, pure=False) for _ in range(50)])
    for _ in range(3):
        start = time.perf_counter()
        futures = [client.submit(noop, "/work/wt-dask/build/python", "/work/out/eval", task, pure=False)
                   for _ in range(args.tasks)]
        wait(futures)
        seconds = time.perf_counter() - start
        print("%d tasks in %.2f s: %.0f tasks/s, %.2f ms per task" % (args.tasks, seconds, args.tasks / seconds,
                                                                     1000 * seconds / args.tasks))
        del futures
    client.close()
    if cluster:
        cluster.close()


if __name__ == "__main__":
    main()

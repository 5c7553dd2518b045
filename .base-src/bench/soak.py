#!/usr/bin/env python3
"""Soak benchmark (not in CI): mixed load on a real server for --minutes (default 30), sampling the
server's RSS, open fds, threads and WAL size every --sample-s (default 60 s). The figures should
stay flat. Load: 4 clients submitting every kind (small specs), polling, listing and cancelling.

  python3 bench/soak.py --binary build/cablessail --minutes 30
"""
import argparse
import http.client
import json
import os
import random
import re
import subprocess
import sys
import tempfile
import threading
import time

SC = {"preset": "solar_cruiser"}
REQUESTS = [
    {"kind": "poly_fit", "spec": {"x": [0, 1, 2, 3, 4], "y": {"a": [1, 3, 5, 7, 9]}, "orders": [1, 2]}},
    {"kind": "boom_statics", "spec": {"boom": SC, "tendons": [{"tension_n": 30}]}},
    {"kind": "tension_sweep", "spec": {"boom": SC, "tension_n": {"from": 0, "to": 85, "points": 41}}},
    {"kind": "mission_check", "spec": {"spacecraft": "solar_cruiser", "control": "stabilization"}},
    {"kind": "motor_run", "spec": {"mode": "position", "setpoint": {"position_rad": 2.4711}, "duration_s": 2}},
    {"kind": "fk_poly", "spec": {"boom": SC, "tension_n": {"from": 0, "to": 85, "points": 21},
                                 "validation_points": 20}},
    {"kind": "assumed_modes", "spec": {"boom": {"preset": "polycarbonate_rod_3ft"}, "modes": 4}},
    {"kind": "nn_fk", "spec": {"boom": SC, "model": "ccsub", "samples": 200, "layers": 1, "nodes": 8,
                               "epochs": 2, "optimizer": "adam", "seed": 1}},
    {"kind": "prototype_compare", "spec": {"prototype": "polycarbonate_rod_3ft"}},
]


def sample(pid, db):
    status = open(f"/proc/{pid}/status").read()
    rss = int(re.search(r"VmRSS:\s+(\d+)", status).group(1))
    threads = int(re.search(r"Threads:\s+(\d+)", status).group(1))
    fds = len(os.listdir(f"/proc/{pid}/fd"))
    wal = os.path.getsize(db + "-wal") if os.path.exists(db + "-wal") else 0
    return {"rss_kb": rss, "fds": fds, "threads": threads, "wal_bytes": wal}


def client(port, stop, counts, seed):
    rnd = random.Random(seed)
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    ids = []
    while not stop.is_set():
        try:
            op = rnd.random()
            if op < 0.4 or not ids:
                body = dict(rnd.choice(REQUESTS), name=f"soak-{seed}-{counts['submit']}")
                conn.request("POST", "/v1/jobs", json.dumps(body), {"Content-Type": "application/json"})
                r = conn.getresponse()
                data = r.read()
                if r.status == 202:
                    ids.append(json.loads(data)["id"])
                    ids = ids[-200:]
                else:  # every soak spec is valid: a refusal is a finding, not load
                    counts["refused"] += 1
                counts["submit"] += 1
            elif op < 0.8:
                conn.request("GET", "/v1/jobs/" + rnd.choice(ids))
                conn.getresponse().read()
                counts["poll"] += 1
            elif op < 0.95:
                conn.request("GET", "/v1/jobs?limit=50")
                conn.getresponse().read()
                counts["list"] += 1
            else:
                conn.request("POST", f"/v1/jobs/{rnd.choice(ids)}/cancel", "{}",
                             {"Content-Type": "application/json"})
                conn.getresponse().read()
                counts["cancel"] += 1
        except (OSError, http.client.HTTPException):
            counts["errors"] += 1
            conn.close()
            conn = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
            time.sleep(0.1)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--binary", default="build/cablessail")
    ap.add_argument("--minutes", type=float, default=30)
    ap.add_argument("--sample-s", type=float, default=60)
    args = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="cablessail-soak-")
    db = os.path.join(tmp, "soak.db")
    server = subprocess.Popen([args.binary, "serve", "--db", db, "--port", "0"],
                              stdout=subprocess.PIPE, text=True)
    port = int(re.search(r"http://[^:]+:(\d+)", server.stdout.readline()).group(1))
    stop = threading.Event()
    counts = {"submit": 0, "refused": 0, "poll": 0, "list": 0, "cancel": 0, "errors": 0}
    threads = [threading.Thread(target=client, args=(port, stop, counts, i)) for i in range(4)]
    for t in threads:
        t.start()
    samples = [dict(t_s=0, **sample(server.pid, db))]
    start = time.time()
    try:
        while time.time() - start < args.minutes * 60:
            time.sleep(min(args.sample_s, args.minutes * 60 - (time.time() - start)))
            samples.append(dict(t_s=round(time.time() - start), **sample(server.pid, db)))
            print(json.dumps(samples[-1]), flush=True)
    finally:
        stop.set()
        for t in threads:
            t.join()
        server.terminate()
        server.wait()
    summary = {k: {"min": min(s[k] for s in samples[1:] or samples), "max": max(s[k] for s in samples[1:] or samples)}
               for k in ("rss_kb", "fds", "threads", "wal_bytes")}
    print(json.dumps({"minutes": args.minutes, "requests": counts, "after_first_sample": summary}))


if __name__ == "__main__":
    sys.exit(main())

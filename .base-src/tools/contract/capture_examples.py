#!/usr/bin/env python3
"""Makes the examples the OpenAPI document carries, from real runs, never by hand:

- schemas/examples/<kind>.result.json: `build/cablessail run <kind>.request.json`'s output;
- schemas/examples/<operationId>.json: {"status", "body"} of a real exchange with a live server
  (jobs, kinds, health and every sweep route; the sweep is examples/requests/submitSweep.json).

Usage: python3 tools/contract/capture_examples.py [path/to/cablessail]; then rebuild (the examples
are compiled in). tools/contract/check.mjs validates every example against its schema."""

import glob
import json
import os
import subprocess
import sys
import time
import urllib.error
import urllib.request

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
EXAMPLES = os.path.join(ROOT, "schemas", "examples")
sys.path.insert(0, os.path.join(ROOT, "tests", "contract"))
from live_server import LiveServer  # noqa: E402


def write(name, value):
    with open(os.path.join(EXAMPLES, name + ".json"), "w") as f:
        json.dump(value, f, sort_keys=True, separators=(",", ":"))  # compact: served in /openapi.json
        f.write("\n")


def call(url, method="GET", body=None):
    """{"status", "body"} of one exchange; a text (CSV) body is kept as a string."""
    data = json.dumps(body).encode() if body is not None else None
    # X-Requested-With: a bodiless POST (cancel, retry) needs it past the cross-site guard.
    headers = {"Content-Type": "application/json"} if data else {"X-Requested-With": "capture"}
    req = urllib.request.Request(url, data=data, method=method, headers=headers)
    try:
        with urllib.request.urlopen(req) as r:
            status, ctype, text = r.status, r.headers.get("Content-Type", ""), r.read()
    except urllib.error.HTTPError as e:
        status, ctype, text = e.code, e.headers.get("Content-Type", ""), e.read()
    return {"status": status, "body": json.loads(text) if "json" in ctype else text.decode()}


def wait_for(url, done):
    for _ in range(600):
        got = call(url)
        if done(got["body"]):
            return got
        time.sleep(0.05)
    raise RuntimeError("gave up waiting on " + url)


def capture_sweeps(s):
    """The sweep routes' examples: a small mission_check sweep (schemas/examples/requests/
    submitSweep.json) submitted, run, read, extended, cancelled and retried."""
    request = json.load(open(os.path.join(EXAMPLES, "requests", "submitSweep.json")))
    submitted = call(s.url + "/v1/sweeps", "POST", request)
    write("submitSweep", submitted)
    base = s.url + "/v1/sweeps/" + submitted["body"]["id"]
    write("getSweep", wait_for(base, lambda b: b["state"] == "succeeded"))
    write("listSweeps", call(s.url + "/v1/sweeps?limit=20"))
    write("getSweepTable", call(base + "/table"))
    write("getSweepTableCsv", call(base + "/table.csv"))
    extended = call(base + "/extend", "POST", {"axes": [{"path": "/margin", "values": [4]}]})
    write("extendSweep", extended)
    wait_for(base, lambda b: b["state"] == "succeeded")
    write("retrySweep", call(base + "/retry", "POST"))
    write("cancelSweep", call(base + "/cancel", "POST"))
    return 8


def main():
    binary = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build", "cablessail")
    os.environ["CABLESSAIL_BINARY"] = binary
    requests = sorted(glob.glob(os.path.join(EXAMPLES, "*.request.json")))
    for path in requests:
        kind = os.path.basename(path).split(".")[0]
        out = subprocess.run([binary, "run", path], capture_output=True, text=True, check=True)
        write(kind + ".result", json.loads(out.stdout))
    boom = json.load(open(os.path.join(EXAMPLES, "boom_statics.request.json")))
    with LiveServer("--workers", "1") as s:
        submitted = call(s.url + "/v1/jobs", "POST", boom)
        write("submitJob", submitted)
        job_id = submitted["body"]["id"]
        for _ in range(100):
            got = call(s.url + "/v1/jobs/" + job_id)
            if got["body"]["state"] == "succeeded":
                break
        write("getJob", got)
        write("listJobs", call(s.url + "/v1/jobs?kind=boom_statics&limit=20"))
        write("listKinds", call(s.url + "/v1/kinds"))
        write("getHealth", call(s.url + "/healthz"))
        sweeps = capture_sweeps(s)
    with LiveServer("--workers", "0") as s:  # a queued job, cancelled at once
        job_id = call(s.url + "/v1/jobs", "POST", boom)["body"]["id"]
        write("cancelJob", call(s.url + "/v1/jobs/" + job_id + "/cancel", "POST"))
    print("capture_examples: %d results and %d exchanges in %s" % (len(requests), 6 + sweeps, EXAMPLES))


if __name__ == "__main__":
    main()

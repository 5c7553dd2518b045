#!/usr/bin/env python3
"""Thousands of slow clients against a real cablessail, bare or behind deploy/nginx (issue 27).

Holds --slow connections that each send a request line and then one header line every
--interval seconds (reconnecting when the server drops them, as slowloris does), times /healthz on
fresh connections meanwhile, and samples the server's RSS and thread count: before the spike,
at its peak, and --settle seconds after the slow clients are gone (pool threads retire after 30 s
idle). Prints one JSON line. Example (docs/benchmarks.md):

    python3 bench/slow_heads.py --binary build/cablessail --slow 4000
    python3 bench/slow_heads.py --binary build/cablessail --slow 4000 --proxy
    python3 bench/slow_heads.py --binary build/cablessail --slow 4200 --proxy --worker-connections 4096
"""
import argparse
import json
import os
import re
import resource
import selectors
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "tests", "deploy"))
from proxy_probe import exchange, start_nginx  # noqa: E402  (nginx started as the ctest does)


def proc_status(pid):
    fields = {}
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            key, _, value = line.partition(":")
            fields[key] = value.split()
    return int(fields["VmRSS"][0]) // 1024, int(fields["Threads"][0])


class SlowCrowd:
    """--slow trickling connections kept up by one selector thread."""

    def __init__(self, port, count, interval):
        self.port, self.count, self.interval = port, count, interval
        self.stop, self.open, self.reconnects = threading.Event(), 0, 0
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()

    def connect(self, sel, due):
        try:
            s = socket.create_connection(("127.0.0.1", self.port), timeout=2)
            s.sendall(b"GET /healthz HTTP/1.1\r\nHost: 127.0.0.1:%d\r\n" % self.port)
            s.setblocking(False)
            sel.register(s, selectors.EVENT_READ)
            due[s] = time.monotonic() + self.interval
        except OSError:
            time.sleep(0.01)

    def run(self):
        sel, due = selectors.DefaultSelector(), {}
        while not self.stop.is_set():
            while len(due) < self.count and not self.stop.is_set():
                self.connect(sel, due)
                if len(due) % 200 == 0:
                    break  # serve the ones already open now and then
            self.open = len(due)
            for key, _ in sel.select(timeout=0.1):
                try:
                    gone = key.fileobj.recv(4096) == b""
                except OSError:
                    gone = True
                if gone:
                    self.drop(sel, due, key.fileobj)
            now = time.monotonic()
            for s, when in list(due.items()):
                if when <= now:
                    try:
                        s.send(b"X-Slow: 1\r\n")
                        due[s] = now + self.interval
                    except OSError:
                        self.drop(sel, due, s)
        for s in list(due):
            self.drop(sel, due, s)

    def drop(self, sel, due, s):
        sel.unregister(s)
        del due[s]
        s.close()
        self.reconnects += 1

    def close(self):
        self.stop.set()
        self.thread.join(timeout=30)


def probe(port, count, pause):
    times = []
    for _ in range(count):
        start = time.monotonic()
        try:
            ok = exchange(port, b"GET /healthz HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nConnection: close\r\n\r\n" % port,
                          timeout=5.0).startswith(b"HTTP/1.1 200")
        except OSError:
            ok = False
        times.append((time.monotonic() - start) * 1000 if ok else None)
        time.sleep(pause)
    within = sum(1 for t in times if t is not None and t < 1000)
    answered = sorted(t for t in times if t is not None)
    return {"probes": count, "within_1s": within,
            "p50_ms": round(answered[len(answered) // 2], 1) if answered else None,
            "max_ms": round(answered[-1], 1) if answered else None}


def set_worker_connections(nginx, tmp, count):
    """Rewrites worker_connections in the running nginx's configuration and reloads it."""
    conf = os.path.join(tmp, "nginx", "nginx.conf")
    with open(conf) as f:
        text = re.sub(r"worker_connections \d+;", f"worker_connections {count};", f.read())
    with open(conf, "w") as f:
        f.write(text)
    nginx.send_signal(signal.SIGHUP)
    time.sleep(2)  # the new worker takes over; the old one leaves once idle


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--binary", required=True)
    ap.add_argument("--proxy", action="store_true", help="through deploy/nginx/cablessail.conf")
    ap.add_argument("--slow", type=int, default=4000)
    ap.add_argument("--interval", type=float, default=5.0, help="seconds between header lines")
    ap.add_argument("--probes", type=int, default=24)
    ap.add_argument("--settle", type=float, default=40.0)
    ap.add_argument("--worker-connections", type=int,
                    help="nginx's worker_connections (the probe's nginx.conf has 8192)")
    ap.add_argument("server_args", nargs="*", help="extra `serve` options after --")
    args = ap.parse_args()
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    resource.setrlimit(resource.RLIMIT_NOFILE, (hard, hard))

    tmp = tempfile.mkdtemp(prefix="cablessail-slow-")
    server = subprocess.Popen([args.binary, "serve", "--db", os.path.join(tmp, "slow.db"), "--port",
                               "0", "--workers", "1", "--allowed-hosts", "127.0.0.1"] + args.server_args,
                              stdout=subprocess.PIPE, text=True)
    nginx = None
    try:
        port = int(re.search(r"http://[^:]+:(\d+)", server.stdout.readline()).group(1))
        if args.proxy:
            nginx, port = start_nginx(tmp, port)
            if args.worker_connections:
                set_worker_connections(nginx, tmp, args.worker_connections)
        out = {"mode": "proxy" if args.proxy else "direct", "slow": args.slow,
               "worker_connections": args.worker_connections or (8192 if args.proxy else None),
               "interval_s": args.interval, "load_before": os.getloadavg()[0]}
        probe(port, 3, 0.1)
        out["rss_mb_before"], out["threads_before"] = proc_status(server.pid)
        crowd = SlowCrowd(port, args.slow, args.interval)
        until = time.monotonic() + 120
        while crowd.open < args.slow * 0.98 and time.monotonic() < until:
            time.sleep(0.5)
        out["slow_open"] = crowd.open
        peak = [0, 0]
        sampling = threading.Event()

        def sample():
            while not sampling.wait(0.5):
                rss, threads = proc_status(server.pid)
                peak[0], peak[1] = max(peak[0], rss), max(peak[1], threads)

        sampler = threading.Thread(target=sample, daemon=True)
        sampler.start()
        out["healthz"] = probe(port, args.probes, 0.5)
        out["slow_open_end"], out["slow_reconnects"] = crowd.open, crowd.reconnects
        crowd.close()
        sampling.set()
        sampler.join()
        out["rss_mb_peak"], out["threads_peak"] = peak
        time.sleep(args.settle)
        out["rss_mb_after"], out["threads_after"] = proc_status(server.pid)
        out["load_after"] = os.getloadavg()[0]
        print(json.dumps(out))
    finally:
        if nginx:
            nginx.terminate()
            nginx.wait()
        server.terminate()
        server.wait()
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()

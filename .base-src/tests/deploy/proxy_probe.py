#!/usr/bin/env python3
"""Hostile-network probes against a real cablessail server, directly or behind deploy/nginx.

Starts `cablessail serve` on a temporary SQLite file (and, with --proxy, Debian's nginx with
deploy/nginx/cablessail.conf, ports rewritten), then:
  * functional probes: 3 pipelined GETs answered, a chunked body over the limit refused with 413,
    a raw '%' in Idempotency-Key refused (proxy);
  * load probes: N idle connections and M slowloris connections (a header line per second,
    reconnecting when dropped) held open while /healthz is timed on fresh connections.
Prints one JSON line of measurements; with --assert exits 1 unless every probe passed and every
health check answered within --max-healthz-ms.
"""
import argparse
import json
import os
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import threading
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_port(port, timeout=10.0):
    until = time.time() + timeout
    while time.time() < until:
        try:
            socket.create_connection(("127.0.0.1", port), timeout=0.5).close()
            return
        except OSError:
            time.sleep(0.05)
    raise RuntimeError(f"nothing listens on {port}")


def exchange(port, data, timeout=3.0):
    """Sends raw bytes, half-closes, returns everything read until close or timeout."""
    s = socket.create_connection(("127.0.0.1", port), timeout=timeout)
    s.sendall(data)
    chunks, until = [], time.time() + timeout
    try:
        while time.time() < until:
            chunk = s.recv(65536)
            if not chunk:
                break
            chunks.append(chunk)
    except socket.timeout:
        pass
    s.close()
    return b"".join(chunks)


def probe_pipelining(port):
    req = b"GET /healthz HTTP/1.1\r\nHost: probe\r\n\r\n"
    start = time.time()
    out = exchange(port, req * 2 + req.replace(b"\r\n\r\n", b"\r\nConnection: close\r\n\r\n"))
    return {"answers": len(re.findall(rb"HTTP/1\.1 200", out)), "seconds": round(time.time() - start, 3)}


def probe_chunked(port, total_bytes):
    head = (b"POST /v1/jobs HTTP/1.1\r\nHost: probe\r\nContent-Type: application/json\r\n"
            b"Transfer-Encoding: chunked\r\n\r\n")
    s = socket.create_connection(("127.0.0.1", port), timeout=5)
    s.sendall(head)
    chunk = b" " * 65536
    sent = 0
    try:
        while sent < total_bytes:
            s.sendall(b"%x\r\n" % len(chunk) + chunk + b"\r\n")
            sent += len(chunk)
    except OSError:
        pass  # the server may close once the limit is passed
    try:
        s.sendall(b"0\r\n\r\n")
    except OSError:
        pass
    out = b""
    try:
        while True:
            part = s.recv(65536)
            if not part:
                break
            out += part
            if b"\r\n\r\n" in out and len(out) > 200:
                break
    except OSError:
        pass
    s.close()
    m = re.match(rb"HTTP/1\.1 (\d+)", out)
    return {"status": int(m.group(1)) if m else None, "sent_bytes": sent}


def probe_percent_key(port):
    body = json.dumps({"kind": "poly_fit", "spec": {"x": [0, 1, 2], "y": {"a": [1, 2, 3]},
                                                    "orders": [1]}}).encode()
    req = (b"POST /v1/jobs HTTP/1.1\r\nHost: probe\r\nContent-Type: application/json\r\n"
           b"Idempotency-Key: a%%41\r\nConnection: close\r\nContent-Length: %d\r\n\r\n" % len(body)) + body
    m = re.match(rb"HTTP/1\.1 (\d+)", exchange(port, req))
    return int(m.group(1)) if m else None


class Pressure:
    """Idle and slowloris connections held open in background threads."""

    def __init__(self, port, idle, slow):
        self.port, self.stop = port, threading.Event()
        self.idle = []
        for _ in range(idle):
            try:
                self.idle.append(socket.create_connection(("127.0.0.1", port), timeout=5))
            except OSError:
                break
        self.threads = [threading.Thread(target=self.slowloris, daemon=True) for _ in range(slow)]
        for t in self.threads:
            t.start()

    def slowloris(self):
        while not self.stop.is_set():
            try:
                s = socket.create_connection(("127.0.0.1", self.port), timeout=5)
                s.sendall(b"GET /healthz HTTP/1.1\r\nHost: probe\r\n")
                i = 0
                while not self.stop.wait(1.0):
                    s.sendall(b"X-Slow-%d: 1\r\n" % i)
                    i += 1
            except OSError:
                time.sleep(0.2)  # dropped by the server: come back, as slowloris does

    def close(self):
        self.stop.set()
        for t in self.threads:
            t.join(timeout=3)
        for s in self.idle:
            s.close()


def time_healthz(port, seconds, interval=0.25, timeout=2.0):
    latencies, failures = [], 0
    until = time.time() + seconds
    while time.time() < until:
        start = time.time()
        try:
            out = exchange(port, b"GET /healthz HTTP/1.1\r\nHost: probe\r\nConnection: close\r\n\r\n",
                           timeout=timeout)
            if not out.startswith(b"HTTP/1.1 200"):
                failures += 1
        except OSError:
            failures += 1
        latencies.append((time.time() - start) * 1000)
        time.sleep(interval)
    latencies.sort()
    return {"checks": len(latencies), "failures": failures,
            "p50_ms": round(latencies[len(latencies) // 2], 1), "max_ms": round(latencies[-1], 1)}


def start_nginx(tmp, upstream_port):
    port = free_port()
    conf = open(os.path.join(ROOT, "deploy", "nginx", "cablessail.conf")).read()
    conf = conf.replace("server 127.0.0.1:8080;", f"server 127.0.0.1:{upstream_port};")
    conf = conf.replace("listen 8443 ", f"listen 127.0.0.1:{port} ")
    prefix = os.path.join(tmp, "nginx")
    os.makedirs(os.path.join(prefix, "logs"))
    os.chmod(tmp, 0o755)
    os.chmod(prefix, 0o777)
    with open(os.path.join(prefix, "cablessail.conf"), "w") as f:
        f.write(conf)
    with open(os.path.join(prefix, "nginx.conf"), "w") as f:
        f.write(f"""worker_processes 1;
worker_rlimit_nofile 16384;
error_log {prefix}/logs/error.log warn;
pid {prefix}/nginx.pid;
events {{ worker_connections 8192; }}
http {{
    access_log off;
    client_body_temp_path {prefix}/body; proxy_temp_path {prefix}/proxy;
    fastcgi_temp_path {prefix}/fcgi; uwsgi_temp_path {prefix}/uwsgi; scgi_temp_path {prefix}/scgi;
    include {prefix}/cablessail.conf;
}}
""")
    proc = subprocess.Popen([shutil.which("nginx") or "/usr/sbin/nginx", "-p", prefix, "-c",
                             os.path.join(prefix, "nginx.conf"), "-g", "daemon off;"])
    wait_port(port)
    return proc, port


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--binary", required=True)
    ap.add_argument("--proxy", action="store_true", help="through deploy/nginx/cablessail.conf")
    ap.add_argument("--idle", type=int, default=2000)
    ap.add_argument("--slow", type=int, default=100)
    ap.add_argument("--seconds", type=float, default=15)
    ap.add_argument("--max-healthz-ms", type=float, default=100)
    ap.add_argument("--assert", dest="check", action="store_true")
    args = ap.parse_args()

    tmp = tempfile.mkdtemp(prefix="cablessail-probe-")
    server = subprocess.Popen([args.binary, "serve", "--db", os.path.join(tmp, "probe.db"), "--port",
                               "0", "--workers", "1"], stdout=subprocess.PIPE, text=True)
    nginx = None
    try:
        line = server.stdout.readline()
        port = int(re.search(r"http://[^:]+:(\d+)", line).group(1))
        if args.proxy:
            nginx, port = start_nginx(tmp, port)
        out = {"mode": "proxy" if args.proxy else "direct",
               "pipelined": probe_pipelining(port),
               "chunked_over_limit": probe_chunked(port, 3 << 20)}
        if args.proxy:
            out["percent_key_status"] = probe_percent_key(port)
        pressure = Pressure(port, args.idle, args.slow)
        out["idle_open"], out["slowloris"] = len(pressure.idle), args.slow
        time.sleep(1.5)  # let the slowloris connections take their places
        out["healthz"] = time_healthz(port, args.seconds)
        pressure.close()
        print(json.dumps(out))
        ok = (out["pipelined"]["answers"] == 3 and out["chunked_over_limit"]["status"] == 413 and
              out["healthz"]["failures"] == 0 and out["healthz"]["max_ms"] <= args.max_healthz_ms and
              out["idle_open"] == args.idle and out.get("percent_key_status", 400) == 400)
        return 0 if ok or not args.check else 1
    finally:
        if nginx:
            nginx.terminate()
            nginx.wait()
        server.terminate()
        server.wait()
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())

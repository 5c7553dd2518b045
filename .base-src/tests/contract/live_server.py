"""Starts the real `cablessail serve` on a free port with a fresh SQLite file, for tests that talk
HTTP to it (the Python counterpart of tests/support/server_process.hpp)."""

import os
import shutil
import subprocess
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def binary():
    path = os.environ.get("CABLESSAIL_BINARY") or os.path.join(ROOT, "build", "cablessail")
    if not os.access(path, os.X_OK):
        raise RuntimeError("no cablessail binary at %s (set CABLESSAIL_BINARY)" % path)
    return path


class LiveServer:
    def __init__(self, *extra_args):
        self.dir = tempfile.mkdtemp(prefix="cablessail-live-")
        args = [binary(), "serve", "--db", os.path.join(self.dir, "jobs.db"), "--port", "0"]
        self.proc = subprocess.Popen(args + list(extra_args), stdout=subprocess.PIPE,
                                     stderr=subprocess.DEVNULL, text=True)
        line = self.proc.stdout.readline()  # "cablessail V listening on http://HOST:PORT (...)"
        if "http://" not in line:
            self.stop()
            raise RuntimeError("server did not start: %r" % line)
        hostport = line.split("http://", 1)[1].split()[0]
        self.url = "http://" + hostport
        self.port = int(hostport.rsplit(":", 1)[1])

    def stop(self):
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.proc.stdout.close()
        shutil.rmtree(self.dir, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()

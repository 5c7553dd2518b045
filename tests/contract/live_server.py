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


def self_signed_cert(directory):
    """(cert.pem, key.pem) made by openssl in `directory`: a self-signed certificate for localhost
    and 127.0.0.1, as docs/team.md makes one."""
    cert, key = os.path.join(directory, "cert.pem"), os.path.join(directory, "key.pem")
    subprocess.run(["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "2",
                    "-subj", "/CN=localhost", "-addext", "subjectAltName=DNS:localhost,IP:127.0.0.1",
                    "-keyout", key, "-out", cert], check=True, capture_output=True, timeout=60)
    return cert, key


class LiveServer:
    """`cablessail serve` with these extra arguments; TLS when they hold --tls-cert (url https)."""

    def __init__(self, *extra_args):
        self.dir = tempfile.mkdtemp(prefix="cablessail-live-")
        args = [binary(), "serve", "--db", os.path.join(self.dir, "jobs.db"), "--port", "0"]
        self.proc = subprocess.Popen(args + list(extra_args), stdout=subprocess.PIPE,
                                     stderr=subprocess.DEVNULL, text=True)
        line = self.proc.stdout.readline()  # "cablessail V listening on http(s)://HOST:PORT (...)"
        scheme = "https://" if "https://" in line else "http://"
        if scheme not in line:
            self.stop()
            raise RuntimeError("server did not start: %r" % line)
        hostport = line.split(scheme, 1)[1].split()[0]
        self.url = scheme + hostport
        self.port = int(hostport.rsplit(":", 1)[1])

    def create_token(self, user, project="p", role="writer"):
        """`cablessail token create` on this server's database: the token (for --auth required)."""
        out = subprocess.run([binary(), "token", "create", "--db", os.path.join(self.dir, "jobs.db"),
                              "--user", user, "--project", project, "--role", role],
                             capture_output=True, text=True, check=True, timeout=30)
        return out.stdout.strip()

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

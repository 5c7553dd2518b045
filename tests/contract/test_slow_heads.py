"""Slow request heads against the real server (api/head_guard.hpp): past --max-pending-heads the
oldest unfinished heads are closed first and /healthz still answers within 1 s; a head trickled
in line by line is cut at --head-timeout-s (plain and TLS handshake), while an idle keep-alive
wait does not count against the next request's head. Behind deploy/nginx (Debian's nginx, started
as tests/deploy/proxy_probe.py does): health holds while one address holds 300 slow heads there,
and nginx's client_header_timeout cuts a trickled head 10 s after the connection opened."""

import os
import shutil
import socket
import ssl
import sys
import tempfile
import time
import unittest

from live_server import ROOT, LiveServer, self_signed_cert

sys.path.insert(0, os.path.join(ROOT, "tests", "deploy"))
from proxy_probe import start_nginx  # noqa: E402

def health(port):
    """A /healthz request naming the server as a local client does (the Host check answers 421
    to other names)."""
    return b"GET /healthz HTTP/1.1\r\nHost: 127.0.0.1:%d\r\n\r\n" % port


def read_response(sock, timeout=5.0):
    """One HTTP response (headers and Content-Length body) from sock, or b'' on close."""
    sock.settimeout(timeout)
    data = b""
    while b"\r\n\r\n" not in data:
        chunk = sock.recv(4096)
        if not chunk:
            return data
        data += chunk
    head, _, body = data.partition(b"\r\n\r\n")
    length = 0
    for line in head.split(b"\r\n")[1:]:
        name, _, value = line.partition(b":")
        if name.strip().lower() == b"content-length":
            length = int(value)
    while len(body) < length:
        chunk = sock.recv(4096)
        if not chunk:
            break
        body += chunk
    return head + b"\r\n\r\n" + body


def probe_ms(port):
    start = time.monotonic()
    with socket.create_connection(("127.0.0.1", port), timeout=5) as s:
        s.sendall(health(port))
        answer = read_response(s)
    if not answer.startswith(b"HTTP/1.1 200"):
        raise AssertionError("healthz answered %r" % answer[:80])
    return (time.monotonic() - start) * 1000


def closed(sock, wait=0.2):
    """True when the server has closed sock (EOF or reset), False while it stays open."""
    sock.settimeout(wait)
    try:
        return sock.recv(1) == b""
    except socket.timeout:
        return False
    except OSError:
        return True


class SlowHeads(unittest.TestCase):
    def test_cap_closes_the_oldest_heads_first_and_health_answers(self):
        with LiveServer("--max-pending-heads", "50", "--head-timeout-s", "60",
                        "--read-timeout-s", "60") as server:
            slow = []
            for _ in range(300):
                s = socket.create_connection(("127.0.0.1", server.port), timeout=5)
                s.sendall(b"GET /healthz HTTP/1.1\r\n")
                slow.append(s)
                time.sleep(0.005)  # the server lists them in the order they were opened
            time.sleep(1.0)
            open_at = [i for i, s in enumerate(slow) if not closed(s, 0.05)]
            self.assertEqual(len(open_at), 50, open_at)
            self.assertGreaterEqual(min(open_at), 240, "an old head outlived newer ones: %s" % open_at)
            for s in slow[-50:]:
                s.sendall(b"X-Slow: 1\r\n")  # still trickling: only the cap closes them
            times = [probe_ms(server.port) for _ in range(24)]
            self.assertLess(max(times), 1000, times)
            for s in slow:
                s.close()

    def test_head_deadline_cuts_a_trickled_head(self):
        with LiveServer("--head-timeout-s", "2", "--read-timeout-s", "60") as server:
            s = socket.create_connection(("127.0.0.1", server.port), timeout=5)
            start = time.monotonic()
            s.sendall(b"GET /healthz HTTP/1.1\r\n")
            while not closed(s, 0.5) and time.monotonic() - start < 10:
                try:
                    s.sendall(b"X-Slow: 1\r\n")
                except OSError:  # reset: closed with our unread lines in its buffer
                    break
            self.assertLess(time.monotonic() - start, 4.0)
            self.assertGreater(time.monotonic() - start, 1.5)
            s.close()

    def test_keep_alive_wait_does_not_count_against_the_next_head(self):
        with LiveServer("--head-timeout-s", "1", "--keep-alive-s", "5") as server:
            with socket.create_connection(("127.0.0.1", server.port), timeout=5) as s:
                s.sendall(health(server.port))
                self.assertTrue(read_response(s).startswith(b"HTTP/1.1 200"))
                time.sleep(2.5)  # idle longer than the head deadline, shorter than keep-alive
                s.sendall(health(server.port))
                self.assertTrue(read_response(s).startswith(b"HTTP/1.1 200"))

    def test_tls_handshake_is_part_of_the_head(self):
        with tempfile.TemporaryDirectory() as d:
            cert, key = self_signed_cert(d)
            with LiveServer("--tls-cert", cert, "--tls-key", key, "--head-timeout-s", "2",
                            "--read-timeout-s", "60") as server:
                silent = socket.create_connection(("127.0.0.1", server.port), timeout=5)
                start = time.monotonic()
                while not closed(silent, 0.5) and time.monotonic() - start < 10:
                    pass
                self.assertLess(time.monotonic() - start, 4.0)
                silent.close()
                context = ssl.create_default_context(cafile=cert)
                raw = socket.create_connection(("127.0.0.1", server.port), timeout=5)
                with context.wrap_socket(raw, server_hostname="localhost") as s:
                    for _ in range(2):  # keep-alive over TLS
                        s.sendall(health(server.port))
                        self.assertTrue(read_response(s).startswith(b"HTTP/1.1 200"))


def open_trickling(port, count):
    socks = []
    for _ in range(count):
        s = socket.create_connection(("127.0.0.1", port), timeout=5)
        s.sendall(b"GET /healthz HTTP/1.1\r\n")
        socks.append(s)
    return socks


@unittest.skipUnless(shutil.which("nginx") or os.access("/usr/sbin/nginx", os.X_OK), "no nginx")
class BehindNginx(unittest.TestCase):
    def test_health_holds_and_nginx_cuts_the_whole_head_at_10_s(self):
        with LiveServer("--allowed-hosts", "127.0.0.1") as server, tempfile.TemporaryDirectory() as tmp:
            nginx, port = start_nginx(tmp, server.port)
            try:
                start = time.monotonic()
                slow = open_trickling(port, 300)  # one address, far past limit_conn's 32
                times = [probe_ms(port) for _ in range(24)]
                self.assertLess(max(times), 1000, times)
                cut = None
                while cut is None and time.monotonic() - start < 15:
                    for s in slow:
                        try:
                            s.sendall(b"X-Slow: 1\r\n")
                        except OSError:
                            pass
                    if closed(slow[0], 1.0):
                        cut = time.monotonic() - start
                self.assertIsNotNone(cut, "nginx kept a trickled head open 15 s")
                self.assertGreater(cut, 9.0)
                self.assertLess(cut, 12.5)
                for s in slow:
                    s.close()
            finally:
                nginx.terminate()
                nginx.wait()


if __name__ == "__main__":
    unittest.main()

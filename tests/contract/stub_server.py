"""A scripted HTTP server for client tests of answers a real server gives only in rare states
(503 while its database cannot be written): each request gets the next (status, headers, body) of
the script, the last one repeating; the requests seen are kept as (method, path, time)."""

import json
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer


class StubServer:
    def __init__(self, script):
        self.script, self.requests = list(script), []
        stub = self

        class Handler(BaseHTTPRequestHandler):
            def answer(self):
                length = int(self.headers.get("Content-Length") or 0)
                if length:
                    self.rfile.read(length)
                stub.requests.append((self.command, self.path, time.monotonic()))
                status, headers, body = stub.script[min(len(stub.requests), len(stub.script)) - 1]
                data = json.dumps(body).encode() if body is not None else b""
                self.send_response(status)
                for name, value in headers.items():
                    self.send_header(name, value)
                if body is not None:
                    self.send_header("Content-Type", "application/json" if status < 400
                                     else "application/problem+json")
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

            do_GET = do_POST = do_PATCH = answer

            def log_message(self, *args):
                pass

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.url = "http://127.0.0.1:%d" % self.httpd.server_address[1]
        self.thread = threading.Thread(target=self.httpd.serve_forever, daemon=True)
        self.thread.start()

    def stop(self):
        self.httpd.shutdown()
        self.httpd.server_close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()


def unavailable(retry_after="1"):
    """The answer of a server whose database cannot be written now (api/http_api.cpp)."""
    return (503, {"Retry-After": retry_after},
            {"type": "urn:cablessail:problem:unavailable", "title": "Service Unavailable",
             "status": 503, "detail": "the database cannot be written now; nothing was stored"})

"""Every route the server answers is in its OpenAPI document, and every operation there is answered.

The routes are read from the router table in api/*.cpp (each `Add("METHOD", "/path", ...)` line),
the document from a live server's GET /openapi.json. Then each documented operation is called on
the live server with an id that does not exist and a body the server must refuse, and the status
it answers must be one the document lists for that operation (a route the document invents would
answer 404 "no route" or 405, which the check tells apart from a documented 404)."""

import glob
import json
import os
import re
import sys
import unittest
import urllib.error
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from live_server import ROOT, LiveServer  # noqa: E402

ROUTE = re.compile(r'\bAdd\(\s*"(GET|POST|PUT|PATCH|DELETE)",\s*"([^"]+)"')


def router_routes():
    routes = set()
    for path in glob.glob(os.path.join(ROOT, "api", "*.cpp")):
        with open(path, encoding="utf-8") as f:
            routes.update((m.group(1), m.group(2)) for m in ROUTE.finditer(f.read()))
    return routes


def call(url, method, body=None, content_type="application/json"):
    data = body.encode() if body is not None else None
    # X-Requested-With: a bodiless POST needs it past the cross-site guard (else 403).
    headers = {"Content-Type": content_type} if data is not None else {"X-Requested-With": "test"}
    req = urllib.request.Request(url, data=data, method=method, headers=headers)
    try:
        with urllib.request.urlopen(req, timeout=10) as r:
            return r.status, r.read()
    except urllib.error.HTTPError as e:
        return e.code, e.read()


class OpenApiRoutes(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.server = LiveServer("--workers", "0")
        status, body = call(cls.server.url + "/openapi.json", "GET")
        assert status == 200, status
        cls.doc = json.loads(body)

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()

    def documented(self):
        """The API operations; the dashboard's (/, /assets/) answer outside the router table."""
        return {(m.upper(), p) for p, item in self.doc["paths"].items() for m in item
                if m in ("get", "post", "put", "patch", "delete")
                and p not in ("/", "/favicon.svg") and not p.startswith("/assets/")}

    def test_router_table_found(self):
        routes = router_routes()
        self.assertGreaterEqual(len(routes), 20, "the router table was not found in api/*.cpp")
        self.assertIn(("POST", "/v1/sweeps"), routes)

    def test_every_route_is_documented(self):
        missing = sorted(router_routes() - self.documented())
        self.assertEqual(missing, [], "routes the server answers but /openapi.json lacks")

    def test_every_documented_operation_is_routed(self):
        invented = sorted(self.documented() - router_routes())
        self.assertEqual(invented, [], "operations in /openapi.json the router does not have")

    def test_dashboard_is_documented(self):
        """The dashboard answers after the router table (api/static_assets.cpp): its page and
        hash-named files are in the document too."""
        self.assertIn("get", self.doc["paths"]["/"])
        self.assertIn("get", self.doc["paths"]["/assets/{file}"])
        status, _ = call(self.server.url + "/", "GET")
        self.assertIn(str(status), self.doc["paths"]["/"]["get"]["responses"])

    def test_every_get_has_head(self):
        for path, item in self.doc["paths"].items():
            if "get" in item:
                self.assertIn("head", item, path)

    def test_documented_statuses_are_the_server_answers(self):
        """Each operation, called with a missing id and a refused body, answers a status its
        document lists (404 for a missing id, 422/400 for a bad body or query)."""
        checked = 0
        for path, item in self.doc["paths"].items():
            for method, op in item.items():
                if method not in ("get", "post", "patch", "head"):
                    continue
                url = self.server.url + re.sub(r"\{[^}]+\}", "nosuchid0", path)
                if path == "/v1/kinds/{kind}":
                    url = self.server.url + "/v1/kinds/no_such_kind"
                if path == "/v1/compare":
                    url += "?ids=nosuchid0,nosuchid1"
                body = "{}" if method in ("post", "patch") else None
                if "requestBody" not in op:
                    body = None  # bodiless POSTs (cancel, retry) are called as curl -X POST
                status, _ = call(url, method.upper(), body)
                self.assertIn(str(status), op["responses"],
                              "%s %s answered %d, not a documented status %s"
                              % (method.upper(), path, status, sorted(op["responses"])))
                checked += 1
        self.assertGreaterEqual(checked, 30)

    def test_problem_statuses_on_bodies(self):
        """Malformed JSON, a wrong media type and an invalid body on each route that takes a
        body answer the 400, 415 and 422 its operation documents."""
        for path, item in self.doc["paths"].items():
            for method, op in item.items():
                if "requestBody" not in op or "{id}" in path:
                    continue
                url = self.server.url + path
                for body, ctype, want in (("{", "application/json", "400"),
                                          ("{}", "text/plain", "415"),
                                          ('{"no_such_field": 1}', "application/json", "422")):
                    status, text = call(url, method.upper(), body, ctype)
                    self.assertEqual(str(status), want, "%s %s %s: %s" % (method, path, body, text))
                    self.assertIn(want, op["responses"], "%s %s" % (method, path))
                    problem = json.loads(text)
                    self.assertEqual(problem["status"], status)


if __name__ == "__main__":
    unittest.main()

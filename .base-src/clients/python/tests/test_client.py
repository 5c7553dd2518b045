"""The Python client against a live `cablessail serve` (real HTTP, real SQLite file)."""

import os
import sys
import unittest
import urllib.request

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, os.path.join(HERE, "..", "..", "..", "tests", "contract"))
from live_server import LiveServer  # noqa: E402

import cablessail_client as cs  # noqa: E402

SC = {"preset": "solar_cruiser"}
BOOM = {"boom": SC, "model": "ccsub",
        "tendons": [{"routing": "direct", "angle_deg": 0, "tension_n": 84.5198}]}


class CountingClient(cs.Client):
    """Counts the answers by status, to see the client use ETags."""

    def __init__(self, *a, **k):
        super().__init__(*a, **k)
        self.statuses = []

    def _request(self, method, path, body=None, headers=None):
        out = super()._request(method, path, body, headers)
        self.statuses.append(out[0])
        return out


class WithWorkers(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.server = LiveServer("--workers", "2")
        cls.client = cs.Client(cls.server.url)

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()

    def test_submit_wait_result(self):
        job = self.client.submit("boom_statics", BOOM, name="py", tags=["py-test"])
        self.assertEqual(job["state"], "queued")
        done = self.client.wait(job, timeout_s=30)
        self.assertEqual(done["state"], "succeeded")
        result = self.client.result(done)
        self.assertEqual(result["spec_hash"], done["spec_hash"])
        self.assertIn("summary", result)

    def test_wait_reports_live_progress(self):
        client = CountingClient(self.server.url)
        spec = {"boom": SC, "model": "ccsub", "samples": 5000, "layers": 3, "nodes": 64,
                "epochs": 240, "optimizer": "adam", "seed": 1}  # seconds of training: seen running by 1 s polls
        seen, etas, epochs = [], [], []

        def note(job):
            seen.append(job["progress"])
            if job["state"] == "running" and job["progress"] > 0:
                etas.append(job["eta_s"])
            if job["phase"] == "training":
                epochs.append(job["live"])

        done = client.wait(client.submit("nn_fk", spec), timeout_s=120, on_progress=note)
        self.assertEqual(done["state"], "succeeded")
        self.assertIsNone(done["eta_s"])
        self.assertEqual(seen, sorted(seen))  # progress only grows
        self.assertTrue(etas, "the job was never seen running with progress")
        self.assertTrue(all(e is not None and e >= 0 for e in etas), etas)
        self.assertTrue(epochs, "no live training numbers seen")
        for live in epochs:
            self.assertEqual(live["epochs"], spec["epochs"])
            self.assertTrue(1 <= live["epoch"] <= spec["epochs"], live)
            self.assertGreater(live["training_loss"], 0)
        self.assertEqual([e["epoch"] for e in epochs], sorted(e["epoch"] for e in epochs))

    def test_validation_error_names_the_field(self):
        bad = {"boom": {"preset": "solar_cruiser", "length_m": -1}, "model": "ccsub",
               "tendons": [{"tension_n": 10}]}
        with self.assertRaises(cs.ValidationError) as ctx:
            self.client.submit("boom_statics", bad)
        self.assertEqual(ctx.exception.status, 422)
        self.assertIn("/spec/boom/length_m", [e.path for e in ctx.exception.errors])

    def test_unknown_job_is_not_found(self):
        with self.assertRaises(cs.NotFound) as ctx:
            self.client.get("no-such-job")
        self.assertEqual(ctx.exception.problem["status"], 404)

    def test_table_as_dicts_and_csv(self):
        spec = {"boom": SC, "tension_n": {"from": 0, "to": 80, "points": 5}}
        result = self.client.run("tension_sweep", spec, timeout_s=30)
        rows = self.client.table(result, "/sweeps/0/table")
        self.assertEqual(len(rows), 5)
        columns = result["sweeps"][0]["table"]["columns"]
        self.assertEqual(list(rows[0]), columns)
        tension = next(c for c in columns if c.startswith("tension"))
        self.assertEqual([r[tension] for r in rows], [0, 20, 40, 60, 80])
        text = self.client.table_csv(result, "/sweeps/0/table")
        lines = text.strip().split("\n")
        self.assertEqual(lines[0].split(","), columns)
        self.assertEqual(len(lines), 6)

    def test_iter_jobs_follows_cursors(self):
        for i in range(5):
            self.client.submit("boom_statics", BOOM, tags=["paging"], name="p%d" % i)
        names = [j["name"] for j in self.client.iter_jobs(tag="paging", limit=2)]
        self.assertEqual(names, ["p4", "p3", "p2", "p1", "p0"])

    def test_sweep(self):
        try:
            sweep = self.client.sweep("boom_statics", BOOM,
                                      [{"path": "/tendons/0/tension_n", "values": [10, 20, 30]}],
                                      mode="grid", collect={"deflection_m": "/tip_deflection_m"})
        except cs.NotFound as e:
            self.skipTest("POST /v1/sweeps is not served by this build (issue 10): %s" % e)
        done = self.client.wait_sweep(sweep, timeout_s=60)
        self.assertEqual(done["state"], "succeeded")
        rows = self.client.sweep_table(done)
        self.assertEqual([r["/tendons/0/tension_n"] for r in rows], [10, 20, 30])
        deflections = [r["deflection_m"] for r in rows]
        self.assertEqual(deflections, sorted(deflections))  # more tension, more deflection
        self.assertGreater(deflections[0], 0)

class AcceptOnly(unittest.TestCase):
    """--workers 0: jobs stay queued, so conflicts and cancellation are deterministic."""

    @classmethod
    def setUpClass(cls):
        cls.server = LiveServer("--workers", "0")
        cls.client = cs.Client(cls.server.url)

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()

    def test_result_of_a_queued_job_is_a_conflict(self):
        job = self.client.submit("boom_statics", BOOM)
        with self.assertRaises(cs.Conflict) as ctx:
            self.client.result(job)
        self.assertEqual(ctx.exception.errors, [cs.FieldError("/state", "is queued, not succeeded")])

    def test_cancel_then_wait_raises_job_failed(self):
        job = self.client.submit("boom_statics", BOOM)
        self.assertEqual(self.client.cancel(job)["state"], "cancelled")
        with self.assertRaises(cs.JobFailed) as ctx:
            self.client.wait(job, timeout_s=5)
        self.assertEqual(ctx.exception.job["state"], "cancelled")

    def test_wait_sends_etags_and_times_out(self):
        client = CountingClient(self.server.url)
        job = client.submit("boom_statics", BOOM)
        with self.assertRaises(TimeoutError):
            client.wait(job, timeout_s=2.5)  # Retry-After: 1 → about three polls
        polls = client.statuses[1:]
        self.assertEqual(polls[0], 200)
        self.assertGreaterEqual(len(polls), 2)
        self.assertEqual(set(polls[1:]), {304}, "an unchanged job is answered 304 via If-None-Match")

    def test_idempotency_key_replays(self):
        a = self.client.submit("boom_statics", BOOM, idempotency_key="py-key-1")
        b = self.client.submit("boom_statics", BOOM, idempotency_key="py-key-1")
        self.assertEqual(a["id"], b["id"])

    def test_token_is_sent_as_bearer(self):
        client = cs.Client(self.server.url, token="t0ken")
        seen = {}
        original = urllib.request.urlopen

        def spy(req, timeout=None):
            seen["auth"] = req.get_header("Authorization")
            return original(req, timeout=timeout)

        urllib.request.urlopen = spy
        try:
            client.health()
        finally:
            urllib.request.urlopen = original
        self.assertEqual(seen["auth"], "Bearer t0ken")

    def test_unreachable(self):
        with self.assertRaises(cs.Unreachable):
            cs.Client("http://127.0.0.1:1", timeout_s=2).health()


class Offline(unittest.TestCase):
    def test_pointer_and_tables(self):
        doc = {"a/b": {"~x": [1, 2]}, "t": {"columns": ["x", "y"], "rows": [[1, 2], [3, None]]}}
        self.assertEqual(cs.resolve_pointer(doc, "/a~1b/~0x/1"), 2)
        self.assertEqual(cs.to_rows(doc["t"]), [{"x": 1, "y": 2}, {"x": 3, "y": None}])
        self.assertEqual(cs.to_rows({"x": [1, 2], "y": [3, 4]}), [{"x": 1, "y": 3}, {"x": 2, "y": 4}])
        self.assertEqual(cs.rows_to_csv([{"a": "x,y", "b": [1]}, {"a": None}]),
                         'a,b\n"x,y",[1]\n,\n')
        with self.assertRaises(ValueError):
            cs.to_rows({"x": [1], "y": [1, 2]})


if __name__ == "__main__":
    unittest.main()

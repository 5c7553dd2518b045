"""The Python client against a live `cablessail serve` (real HTTP, real SQLite file): jobs,
PATCH, compare, list filters and pages, as_completed, sweeps; a TLS server with a self-signed
certificate made here, auth and a tiny submission rate (401/403/429); 503 from a scripted stub;
and `pip install` of the package into a venv, offline."""

import os
import shutil
import subprocess
import sys
import tempfile
import time
import unittest
import urllib.parse
import urllib.request

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, os.path.join(HERE, "..", "..", "..", "tests", "contract"))
from live_server import LiveServer, self_signed_cert  # noqa: E402
from stub_server import StubServer, unavailable  # noqa: E402

import cablessail_client as cs  # noqa: E402

SC = {"preset": "solar_cruiser"}
BOOM = {"boom": SC, "model": "ccsub",
        "tendons": [{"routing": "direct", "angle_deg": 0, "tension_n": 84.5198}]}


class CountingClient(cs.Client):
    """Counts the answers by status, to see the client use ETags."""

    def __init__(self, *a, **k):
        super().__init__(*a, **k)
        self.statuses = []

    def _request(self, method, path, body=None, headers=None, raw=False):
        out = super()._request(method, path, body, headers, raw)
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

    def test_predict_with_a_trained_network(self):
        spec = {"boom": SC, "model": "cc", "samples": 200, "layers": 1, "nodes": 8, "epochs": 3,
                "batch_size": 32, "optimizer": "adam", "seed": 1}
        job = self.client.wait(self.client.submit("nn_fk", spec), timeout_s=60)
        self.assertEqual(job["state"], "succeeded")
        weights = self.client.result(job)["weights"]
        top = weights["training_range"]["max"][0]
        answer = self.client.predict(job, weights["inputs"],
                                     [[40, 20, 0.002, -0.002], [top + 5, 20, 0.002, -0.002]])
        self.assertEqual(answer["job"], job["id"])
        self.assertEqual(answer["columns"], weights["outputs"])
        self.assertEqual(len(answer["rows"]), 2)
        self.assertEqual(answer["outside_training_range"], [[], ["tension_0_n"]])
        with self.assertRaises(cs.ValidationError) as ctx:
            self.client.predict(job, ["tension_0_n", "tension_180_n"], [[1, 2]])
        self.assertIn("/inputs/columns", [e.path for e in ctx.exception.errors])
        with self.assertRaises(cs.ValidationError) as ctx:
            self.client.predict(job, weights["inputs"], [[1, 2, 3]])
        self.assertEqual(ctx.exception.errors,
                         [cs.FieldError("/inputs/rows/0", "has 3 cells; the columns are 4")])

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

    def test_the_docstring_example_runs(self):
        example = "\n".join(line[4:] for line in cs.__doc__.split("\n") if line.startswith("    "))
        self.assertIn("c.table(result,", example)
        saved = os.environ.get("CABLESSAIL_SERVER")
        os.environ["CABLESSAIL_SERVER"] = self.server.url
        try:
            scope = {}
            exec(example, scope)
        finally:
            if saved is None:
                del os.environ["CABLESSAIL_SERVER"]
            else:
                os.environ["CABLESSAIL_SERVER"] = saved
        self.assertEqual(len(scope["rows"]), 5)

    def test_table_names_arrays_of_points(self):
        result = self.client.run("boom_statics", BOOM, timeout_s=30)
        rows = self.client.table(result, "/backbone_m")
        self.assertEqual(list(rows[0]), ["backbone_m[0]", "backbone_m[1]", "backbone_m[2]"])
        self.assertEqual(list(rows[-1].values()), result["backbone_m"][-1])
        sweep = self.client.run("tension_sweep", {"boom": SC, "tension_n": {"from": 0, "to": 10,
                                                                            "points": 2}})
        self.assertEqual(self.client.table(sweep, "/sweeps/0/table/rows"),
                         self.client.table(sweep, "/sweeps/0/table"))

    def test_patch_with_if_match(self):
        job = self.client.wait(self.client.submit("boom_statics", BOOM, name="before"), 30)
        _, etag = self.client.get(job, with_etag=True)
        edited = self.client.patch(job, name="after", tags=["edited"], note="checked",
                                   if_match=etag)
        self.assertEqual((edited["name"], edited["tags"], edited["note"]),
                         ("after", ["edited"], "checked"))
        with self.assertRaises(cs.PreconditionFailed) as ctx:
            self.client.patch(job, note="again", if_match=etag)
        self.assertEqual(ctx.exception.status, 412)
        cleared = self.client.patch(job, note=None)
        self.assertIsNone(cleared["note"])
        self.assertEqual(cleared["name"], "after")
        with self.assertRaises(cs.ValidationError):
            self.client.patch(job, name="")

    def test_compare(self):
        a = self.client.submit("boom_statics", BOOM)
        other = dict(BOOM, tendons=[dict(BOOM["tendons"][0], tension_n=50)])
        b = self.client.submit("boom_statics", other)
        done = list(self.client.as_completed([a, b], timeout_s=60))
        self.assertEqual(sorted(j["id"] for j in done), sorted([a["id"], b["id"]]))
        self.assertEqual({j["state"] for j in done}, {"succeeded"})
        diff = self.client.compare(a, b)
        differences = {d["pointer"]: d["values"] for d in diff["spec_differences"]}
        self.assertEqual(differences["/spec/tendons/0/tension_n"], [84.5198, 50])
        self.assertEqual(self.client.compare([a["id"], b["id"]]), diff)

    def test_list_every_filter_and_pages(self):
        jobs = [self.client.submit("boom_statics", BOOM, name="Filtered %d" % i,
                                   tags=["lf", "lf-%d" % (i % 2)]) for i in range(3)]
        done = list(self.client.as_completed(jobs, timeout_s=60))
        first = self.client.get(jobs[0])
        page = self.client.list(
            state="succeeded", kind="boom_statics", tag=["lf", "lf-0"], name="filtered",
            created_by=first["created_by"], project=first["project"],
            spec_hash=first["spec_hash"], where=["/result/tip_deflection_m>8",
                                                 '/spec/model="ccsub"'],
            order_by="-finished_at", view="summary", created_after="2000-01-01T00:00:00Z",
            created_before="2999-01-01T00:00:00Z", finished_after="2000-01-01T00:00:00Z",
            finished_before="2999-01-01T00:00:00Z", limit=10)
        self.assertEqual(sorted(j["id"] for j in page["items"]), sorted([jobs[0]["id"], jobs[2]["id"]]))
        self.assertEqual(len(done), 3)
        pages = list(self.client.pages(tag="lf", limit=2))
        self.assertEqual([len(p["items"]) for p in pages], [2, 1])
        self.assertIsNone(pages[-1]["next_cursor"])
        self.assertEqual([j["id"] for p in pages for j in p["items"]],
                         [j["id"] for j in jobs[::-1]])
        with self.assertRaises(cs.ValidationError) as ctx:
            self.client.list(where="/result/x<abc")
        self.assertIn("/query/where", [e.path for e in ctx.exception.errors])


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

    def test_predict_with_a_queued_job_is_a_conflict(self):
        job = self.client.submit("fk_poly", {"boom": SC})
        with self.assertRaises(cs.Conflict) as ctx:
            self.client.predict(job, ["tension_n"], [[10]])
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

        def spy(req, timeout=None, context=None):
            seen["auth"] = req.get_header("Authorization")
            return original(req, timeout=timeout, context=context)

        urllib.request.urlopen = spy
        try:
            client.health()
        finally:
            urllib.request.urlopen = original
        self.assertEqual(seen["auth"], "Bearer t0ken")

    def test_unreachable(self):
        with self.assertRaises(cs.Unreachable):
            cs.Client("http://127.0.0.1:1", timeout_s=2).health()

    def test_as_completed_yields_finished_and_times_out_on_the_rest(self):
        queued = self.client.submit("boom_statics", BOOM)
        cancelled = self.client.cancel(self.client.submit("boom_statics", BOOM))
        seen = []
        with self.assertRaises(TimeoutError) as ctx:
            for job in self.client.as_completed([queued, cancelled["id"]], timeout_s=1.5):
                seen.append(job)
        self.assertEqual([(j["id"], j["state"]) for j in seen], [(cancelled["id"], "cancelled")])
        self.assertIn(queued["id"], str(ctx.exception))

    def test_sweep_cancel_retry_extend_list(self):
        sweep = self.client.sweep("boom_statics", BOOM,
                                  [{"path": "/tendons/0/tension_n", "values": [10, 20]}],
                                  name="py-sweep", tags=["py-sweep"])
        self.assertEqual(sweep["counts"]["queued"], 2)
        self.assertEqual(self.client.cancel_sweep(sweep)["counts"]["cancelled"], 2)
        self.assertEqual(self.client.retry_sweep(sweep)["counts"]["queued"], 2)
        extended = self.client.extend_sweep(sweep, axes=[{"path": "/tendons/0/tension_n",
                                                          "values": [30]}])
        self.assertEqual(extended["counts"]["queued"], 3)
        rows = self.client.sweep_table(sweep)
        self.assertEqual([r["/tendons/0/tension_n"] for r in rows], [10, 20, 30])
        csv_text = self.client.sweep_table_csv(sweep)
        self.assertEqual(len(csv_text.strip().splitlines()), 4)
        self.assertEqual([s["id"] for s in self.client.iter_sweeps(tag="py-sweep", limit=1)],
                         [sweep["id"]])
        self.assertEqual(self.client.list_sweeps(kind="boom_statics", state="queued")["items"][0]
                         ["id"], sweep["id"])
        with self.assertRaises(cs.NotFound):
            self.client.cancel_sweep("s-nope")


class TlsTeamServer(unittest.TestCase):
    """TLS with a self-signed certificate made here (as docs/team.md makes one), auth required
    and one submission per two seconds per token (burst 1): the second is a 429, Retry-After 2."""

    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.TemporaryDirectory()
        cls.cert, key = self_signed_cert(cls.dir.name)
        cls.server = LiveServer("--workers", "0", "--auth", "required", "--tls-cert", cls.cert,
                                "--tls-key", key, "--submit-rate-per-s", "0.5",
                                "--submit-burst", "1")

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()
        cls.dir.cleanup()

    def test_cafile_and_env(self):
        token = self.server.create_token("py-reader", role="reader")
        self.assertTrue(self.server.url.startswith("https://"))
        with self.assertRaises(cs.Unreachable) as ctx:
            cs.Client(self.server.url, token=token).whoami()
        self.assertIn("CABLESSAIL_CACERT", str(ctx.exception))
        me = cs.Client(self.server.url, token=token, cafile=self.cert).whoami()
        self.assertEqual((me["user"], me["role"]), ("py-reader", "reader"))
        saved = {k: os.environ.get(k) for k in ("CABLESSAIL_SERVER", "CABLESSAIL_TOKEN",
                                                 "CABLESSAIL_CACERT")}
        os.environ.update(CABLESSAIL_SERVER=self.server.url, CABLESSAIL_TOKEN=token,
                          CABLESSAIL_CACERT=self.cert)
        try:
            self.assertEqual(cs.Client().whoami()["user"], "py-reader")
        finally:
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v

    def test_typed_errors_401_403(self):
        with self.assertRaises(cs.Unauthorized) as ctx:
            cs.Client(self.server.url, token="", cafile=self.cert).list()
        self.assertEqual(ctx.exception.status, 401)
        reader = cs.Client(self.server.url, cafile=self.cert,
                           token=self.server.create_token("py-reader2", role="reader"))
        with self.assertRaises(cs.Forbidden) as ctx:
            reader.submit("boom_statics", BOOM)
        self.assertEqual(ctx.exception.status, 403)
        self.assertIsInstance(ctx.exception, cs.ApiError)

    def test_429_waits_retry_after_then_raises_when_out_of_retries(self):
        token = self.server.create_token("py-writer")
        client = cs.Client(self.server.url, token=token, cafile=self.cert)
        first = client.submit("boom_statics", BOOM)
        start = time.monotonic()
        second = client.submit("boom_statics", BOOM)  # a 429 first, then accepted
        self.assertGreaterEqual(time.monotonic() - start, 1.9)
        self.assertNotEqual(first["id"], second["id"])
        impatient = cs.Client(self.server.url, token=token, cafile=self.cert, retries=0)
        with self.assertRaises(cs.RateLimited) as ctx:
            impatient.submit("boom_statics", BOOM)
        self.assertEqual(ctx.exception.status, 429)
        self.assertEqual(ctx.exception.retry_after_s, 2)
        unwilling = cs.Client(self.server.url, token=token, cafile=self.cert, max_retry_wait_s=1)
        start = time.monotonic()
        with self.assertRaises(cs.RateLimited):
            unwilling.submit("boom_statics", BOOM)
        self.assertLess(time.monotonic() - start, 1.5)


class RetryStub(unittest.TestCase):
    """503 answers (the database cannot be written now) from a scripted stub."""

    JOB = {"id": "j1", "state": "queued"}

    def test_503_is_retried_after_retry_after(self):
        with StubServer([unavailable("1"), unavailable("1"), (200, {}, self.JOB)]) as stub:
            self.assertEqual(cs.Client(stub.url).get("j1"), self.JOB)
        times = [t for _, _, t in stub.requests]
        self.assertEqual(len(times), 3)
        self.assertTrue(all(b - a >= 0.95 for a, b in zip(times, times[1:])), times)

    def test_retries_are_bounded(self):
        with StubServer([unavailable("0")]) as stub:
            with self.assertRaises(cs.Unavailable) as ctx:
                cs.Client(stub.url, retries=2).get("j1")
        self.assertEqual(len(stub.requests), 3)
        self.assertEqual(ctx.exception.retry_after_s, 0)
        with StubServer([(507, {"Retry-After": "0"}, {"status": 507, "detail": "disk full"})]) as stub:
            with self.assertRaises(cs.Unavailable):
                cs.Client(stub.url).get("j1")
        self.assertEqual(len(stub.requests), 1)
        with StubServer([unavailable("3600")]) as stub:
            with self.assertRaises(cs.Unavailable):
                cs.Client(stub.url).submit("boom_statics", BOOM)
        self.assertEqual(len(stub.requests), 1)

    def test_sweep_statistics_url(self):
        stats = {"column": "deflection_m", "count": 3}
        with StubServer([(200, {}, stats)]) as stub:
            client = cs.Client(stub.url)
            self.assertEqual(client.sweep_statistics("s1", "deflection_m", above=0.5,
                                                     quantiles=[0.1, 0.9]), stats)
            client.sweep_statistics({"id": "s1"}, "verdict", equals=True)
        first, second = (urllib.parse.urlsplit(path) for _, path, _ in stub.requests)
        self.assertEqual(first.path, "/v1/sweeps/s1/statistics")
        self.assertEqual(urllib.parse.parse_qs(first.query),
                         {"column": ["deflection_m"], "above": ["0.5"], "quantiles": ["0.1,0.9"]})
        self.assertEqual(urllib.parse.parse_qs(second.query),
                         {"column": ["verdict"], "equals": ["true"]})
        with self.assertRaises(ValueError):
            cs.Client(stub.url).sweep_statistics("s1", "c", above=1, below=2)


class PipInstall(unittest.TestCase):
    """docs/api.md's install, offline: a venv that sees Debian's setuptools, then pip without an
    index or build isolation."""

    def test_pip_install_into_a_venv_offline(self):
        python = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable
        with tempfile.TemporaryDirectory() as d:
            source = os.path.join(d, "python")  # a copy: pip builds in the source tree
            shutil.copytree(os.path.join(HERE, ".."), source,
                            ignore=shutil.ignore_patterns("tests", "examples", "build",
                                                          "*.egg-info", "__pycache__"))
            venv = os.path.join(d, "venv")
            subprocess.run([python, "-m", "venv", "--system-site-packages", venv], check=True,
                           timeout=120)
            pip = subprocess.run([os.path.join(venv, "bin", "pip"), "install", "-q",
                                  "--no-build-isolation", "--no-index", source],
                                 capture_output=True, text=True, timeout=120)
            self.assertEqual(pip.returncode, 0, pip.stderr)
            shutil.rmtree(source)  # the installed module, not the copy
            out = subprocess.run([os.path.join(venv, "bin", "python"), "-c",
                                  "import cablessail_client as c; print(c.__file__, c.Client)"],
                                 capture_output=True, text=True, timeout=60, cwd=d)
            self.assertEqual(out.returncode, 0, out.stderr)
            self.assertIn(os.path.join(venv, "lib"), out.stdout)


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
        self.assertEqual(cs.to_rows([[1, 2], [3, 4]], ["a", "b"]), [{"a": 1, "b": 2},
                                                                    {"a": 3, "b": 4}])
        self.assertEqual(cs.to_rows([[1, 2]]), [{"0": 1, "1": 2}])
        result = {"fits": [{"coefficients": [1.5, 2]}], "t": doc["t"]}
        client = cs.Client("http://127.0.0.1:1")  # a result is read without the server
        self.assertEqual(client.table(result, "/fits/0/coefficients"),
                         [{"coefficients": 1.5}, {"coefficients": 2}])
        self.assertEqual(client.table(result, "/t/rows"), cs.to_rows(doc["t"]))


if __name__ == "__main__":
    unittest.main()

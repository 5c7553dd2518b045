"""The command-line client (`cablessail submit|get|list|result|cancel|watch`) against a live
server: outputs (tables, --json), --table/--csv, filters, exit codes as `cablessail run`'s, env
variables; TLS with a self-signed certificate (--cacert, CABLESSAIL_CACERT); 429 retried after
Retry-After against a server with a tiny rate limit, 503 against a scripted stub."""

import csv
import io
import json
import os
import subprocess
import sys
import tempfile
import time
import unittest
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from live_server import LiveServer, binary, self_signed_cert  # noqa: E402
from stub_server import StubServer, unavailable  # noqa: E402

BOOM = {"kind": "boom_statics", "tags": ["cli"],
        "spec": {"boom": {"preset": "solar_cruiser"}, "model": "ccsub",
                 "tendons": [{"routing": "direct", "angle_deg": 0, "tension_n": 84.5198}]}}
SWEEP = {"kind": "tension_sweep",
         "spec": {"boom": {"preset": "solar_cruiser"}, "tension_n": {"from": 0, "to": 80, "points": 5}}}


def run_cli(args, server, env=None, stdin=None):
    """`cablessail ARGS --server SERVER` (no --server when SERVER is False), CABLESSAIL_* unset
    unless `env` sets them."""
    e = {k: v for k, v in os.environ.items() if not k.startswith("CABLESSAIL_")}
    e.update(env or {})
    cmd = [binary()] + list(args)
    if server is not False:
        cmd += ["--server", server]
    return subprocess.run(cmd, capture_output=True, text=True, env=e, input=stdin, timeout=120)


class CliTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.server = LiveServer("--workers", "2")
        cls.idle = LiveServer("--workers", "0")  # jobs stay queued
        cls.dir = tempfile.TemporaryDirectory()

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()
        cls.idle.stop()
        cls.dir.cleanup()

    def cli(self, *args, server=None, env=None, stdin=None):
        return run_cli(args, self.server.url if server is None else server, env, stdin)

    def file(self, body):
        f = tempfile.NamedTemporaryFile("w", suffix=".json", dir=self.dir.name, delete=False)
        json.dump(body, f)
        f.close()
        return f.name

    def test_submit_wait_prints_the_result(self):
        out = self.cli("submit", self.file(BOOM), "--wait")
        self.assertEqual(out.returncode, 0, out.stderr)
        result = json.loads(out.stdout)
        self.assertGreater(result["tip_deflection_m"], 8.0)  # docs/kinds/boom_statics.md: 8.129 m at 84.5 N
        self.assertIn("spec_hash", result)

    def test_predict_prints_csv_with_the_range_flags(self):
        """`cablessail predict RESULT.json INPUTS.csv` in-process: an nn_fk result saved with
        `cablessail result`, its outputs per row and the columns outside the training range."""
        job = self.file({"kind": "nn_fk", "spec": {
            "boom": {"preset": "solar_cruiser"}, "model": "cc", "samples": 200, "layers": 1,
            "nodes": 8, "epochs": 3, "batch_size": 32, "optimizer": "adam", "seed": 1}})
        out = self.cli("submit", job)
        self.assertEqual(out.returncode, 0, out.stderr)
        job_id = json.loads(out.stdout)["id"]
        for _ in range(600):
            with urllib.request.urlopen(self.server.url + "/v1/jobs/" + job_id) as r:
                if json.load(r)["state"] not in ("queued", "running"):
                    break
            time.sleep(0.1)
        saved = self.cli("result", job_id)
        self.assertEqual(saved.returncode, 0, saved.stderr)
        result_path = os.path.join(self.dir.name, "nn_result.json")
        with open(result_path, "w") as f:
            f.write(saved.stdout)
        result = json.loads(saved.stdout)
        high = result["weights"]["training_range"]["max"][0] + 10
        inputs = os.path.join(self.dir.name, "poses.csv")
        with open(inputs, "w") as f:
            f.write("tension_180_n,tension_0_n,cable_displacement_0_m,cable_displacement_180_m\r\n")
            f.write("20,40,0.002,-0.002\r\n")
            f.write(f"20,{high},0.002,-0.002\r\n")
        out = run_cli(["predict", result_path, inputs], False)
        self.assertEqual(out.returncode, 0, out.stderr)
        rows = list(csv.reader(io.StringIO(out.stdout)))
        self.assertEqual(rows[0], result["weights"]["outputs"] + ["outside_training_range"])
        self.assertEqual(len(rows), 3)
        self.assertEqual(rows[1][-1], "")
        self.assertEqual(rows[2][-1], "tension_0_n")
        # the same numbers as the server's endpoint, to the last digit
        with urllib.request.urlopen(urllib.request.Request(
                self.server.url + "/v1/jobs/" + job_id + "/predict", method="POST",
                headers={"Content-Type": "application/json"},
                data=json.dumps({"inputs": {"columns": ["tension_180_n", "tension_0_n",
                                                        "cable_displacement_0_m",
                                                        "cable_displacement_180_m"],
                                            "rows": [[20, 40, 0.002, -0.002]]}}).encode())) as r:
            served = json.load(r)
        self.assertEqual([float(v) for v in rows[1][:-1]], served["rows"][0])
        # a non-numeric cell: exit 2, the problem names the row and column
        with open(inputs, "w") as f:
            f.write("tension_180_n,tension_0_n,cable_displacement_0_m,cable_displacement_180_m\n")
            f.write("20,forty,0.002,-0.002\n")
        out = run_cli(["predict", result_path, inputs], False)
        self.assertEqual(out.returncode, 2)
        problem = json.loads(out.stderr)
        self.assertEqual(problem["errors"][0]["path"], "/inputs/rows/0/1")
        # not an estimator's result
        other = self.file({"summary": "a boom_statics result"})
        out = run_cli(["predict", other, inputs], False)
        self.assertEqual(out.returncode, 2)
        self.assertEqual(json.loads(out.stderr)["errors"][0]["path"], "/result")

    def test_submit_get_result_list(self):
        out = self.cli("submit", "-", stdin=json.dumps(BOOM))
        self.assertEqual(out.returncode, 0, out.stderr)
        job = json.loads(out.stdout)
        watched = self.cli("watch", job["id"])
        self.assertEqual(watched.returncode, 0, watched.stderr)
        self.assertEqual(json.loads(watched.stdout)["state"], "succeeded")
        got = json.loads(self.cli("get", job["id"], "--json").stdout)
        self.assertEqual(got["id"], job["id"])
        result = json.loads(self.cli("result", job["id"]).stdout)
        self.assertEqual(result["spec_hash"], got["spec_hash"])
        listed = json.loads(self.cli("list", "--tag", "cli", "--state", "succeeded",
                                     "--limit", "100", "--json").stdout)
        self.assertIn(job["id"], [j["id"] for j in listed["items"]])

    def test_result_table_csv(self):
        result = json.loads(self.cli("submit", self.file(SWEEP), "--wait").stdout)
        sweep_id = json.loads(self.cli("list", "--kind", "tension_sweep", "--limit", "1", "--json")
                              .stdout)["items"][0]["id"]
        out = self.cli("result", sweep_id, "--table", "/sweeps/0/table", "--csv")
        self.assertEqual(out.returncode, 0, out.stderr)
        rows = list(csv.reader(io.StringIO(out.stdout)))
        self.assertEqual(rows[0], result["sweeps"][0]["table"]["columns"])
        self.assertEqual(len(rows), 6)
        text = self.cli("result", sweep_id, "--table", "/sweeps/0/table")
        self.assertEqual(len(text.stdout.strip().split("\n")), 6)
        bad = self.cli("result", sweep_id, "--table", "/nope")
        self.assertEqual(bad.returncode, 2)
        # the rows alone take their names from the table's columns
        rows_only = self.cli("result", sweep_id, "--table", "/sweeps/0/table/rows", "--csv")
        self.assertEqual(next(csv.reader(io.StringIO(rows_only.stdout))),
                         result["sweeps"][0]["table"]["columns"])

    def test_result_csv_names_the_columns_of_an_array_of_points(self):
        job = json.loads(self.cli("submit", self.file(BOOM)).stdout)
        self.assertEqual(self.cli("watch", job["id"]).returncode, 0)
        out = self.cli("result", job["id"], "--table", "/backbone_m", "--csv")
        self.assertEqual(out.returncode, 0, out.stderr)
        rows = list(csv.reader(io.StringIO(out.stdout)))
        self.assertEqual(rows[0], ["backbone_m[0]", "backbone_m[1]", "backbone_m[2]"])
        result = json.loads(self.cli("result", job["id"]).stdout)
        self.assertEqual(len(rows), 1 + len(result["backbone_m"]))
        self.assertEqual([float(x) for x in rows[-1]], result["backbone_m"][-1])

    def test_list_and_get_print_tables(self):
        ids = [json.loads(self.cli("submit", self.file(dict(BOOM, name="table %d" % i,
                                                            tags=["tables"]))).stdout)["id"]
               for i in range(3)]
        for job_id in ids:
            self.assertEqual(self.cli("watch", job_id).returncode, 0)
        out = self.cli("list", "--tag", "tables")
        self.assertEqual(out.returncode, 0, out.stderr)
        lines = out.stdout.strip().split("\n")
        self.assertEqual(lines[0].split(), ["ID", "KIND", "STATE", "PROGRESS", "CREATED", "NAME",
                                            "TAGS"])
        self.assertEqual(len(lines), 4)  # a header and a line per job, newest first
        self.assertEqual([line.split()[0] for line in lines[1:]], ids[::-1])
        self.assertEqual(lines[1].split()[1:4], ["boom_statics", "succeeded", "100%"])
        self.assertIn("table 2", lines[1])
        paged = self.cli("list", "--tag", "tables", "--limit", "2")
        self.assertEqual(len(paged.stdout.strip().split("\n")), 3)
        cursor = paged.stderr.split("more: --cursor ", 1)[1].split()[0]
        rest = self.cli("list", "--tag", "tables", "--limit", "2", "--cursor", cursor)
        self.assertEqual(rest.stdout.strip().split("\n")[1].split()[0], ids[0])
        self.assertNotIn("more:", rest.stderr)
        got = self.cli("get", ids[0])
        self.assertEqual(got.returncode, 0, got.stderr)
        fields = dict(line.split(None, 1) for line in got.stdout.strip().split("\n"))
        self.assertEqual(fields["id:"], ids[0])
        self.assertEqual(fields["state:"], "succeeded")
        self.assertEqual(fields["name:"], "table 0")
        self.assertLess(len(got.stdout.split("\n")), 25)

    def test_list_passes_every_filter(self):
        job = json.loads(self.cli("submit", self.file(dict(BOOM, name="Filter Me",
                                                           tags=["f1", "f2"]))).stdout)
        self.assertEqual(self.cli("watch", job["id"]).returncode, 0)
        got = json.loads(self.cli("get", job["id"], "--json").stdout)
        found = self.cli("list", "--json", "--tag", "f1", "--tag", "f2", "--name", "filter m",
                         "--created-by", got["created_by"], "--project", got["project"],
                         "--spec-hash", got["spec_hash"], "--where", "/result/tip_deflection_m>8",
                         "--where", "/spec/model=\"ccsub\"", "--order-by", "-finished_at",
                         "--view", "summary", "--created-after", "2000-01-01T00:00:00Z",
                         "--finished-before", "2999-01-01T00:00:00Z", "--state", "succeeded",
                         "--kind", "boom_statics")
        self.assertEqual(found.returncode, 0, found.stderr)
        self.assertEqual([j["id"] for j in json.loads(found.stdout)["items"]], [job["id"]])
        none = self.cli("list", "--json", "--tag", "f1", "--where", "/result/tip_deflection_m<8")
        self.assertEqual(json.loads(none.stdout)["items"], [])
        bad = self.cli("list", "--where", "/result/x<abc")
        self.assertEqual(bad.returncode, 2)
        self.assertIn("/query/where", bad.stderr)

    def test_exit_codes(self):
        invalid = dict(BOOM, spec={"boom": {"preset": "solar_cruiser", "length_m": -1}})
        out = self.cli("submit", self.file(invalid))
        self.assertEqual(out.returncode, 2)
        self.assertIn("/spec/boom/length_m", out.stderr)
        self.assertEqual(self.cli("get", "nope").returncode, 2)
        self.assertEqual(self.cli("frobnicate").returncode, 2)
        usage = self.cli("list", "--help")
        self.assertEqual(usage.returncode, 0, usage.stderr)
        self.assertIn("--cacert FILE", usage.stdout)
        self.assertIn("429 and 503 answers are retried up to 3 times", usage.stdout)
        self.assertEqual(self.cli("get", server=False, env={
            "CABLESSAIL_SERVER": "http://127.0.0.1:1"}).returncode, 2)  # usage: no id
        unreachable = self.cli("get", "x", server=False,
                               env={"CABLESSAIL_SERVER": "http://127.0.0.1:1"})
        self.assertEqual(unreachable.returncode, 1)
        self.assertIn("127.0.0.1:1", unreachable.stderr)

    def test_serve_refuses_bad_slurm_polls(self):
        with tempfile.TemporaryDirectory() as d:
            base = [binary(), "serve", "--db", os.path.join(d, "x.db"), "--port", "0",
                    "--executor", "slurm", "--slurm-partition", "debug",
                    "--slurm-shared-dir", os.path.join(d, "shared")]
            for flag, value in (("--slurm-fast-poll-s", "0"), ("--slurm-poll-s", "-1")):
                out = subprocess.run(base + [flag, value], capture_output=True, text=True,
                                     timeout=30)
                self.assertEqual(out.returncode, 2, flag)
                self.assertIn("slurm-poll-s and slurm-fast-poll-s > 0", out.stderr, flag)

    def test_cancel_and_failed_watch(self):
        job = json.loads(self.cli("submit", self.file(BOOM), server=self.idle.url).stdout)
        out = self.cli("cancel", job["id"], server=self.idle.url)
        self.assertEqual(out.returncode, 0, out.stderr)
        self.assertEqual(json.loads(out.stdout)["state"], "cancelled")
        again = self.cli("cancel", job["id"], server=self.idle.url)
        self.assertEqual(again.returncode, 2)  # 409: already finished
        watched = self.cli("watch", job["id"], server=self.idle.url)
        self.assertEqual(watched.returncode, 1)
        self.assertEqual(self.cli("result", job["id"], server=self.idle.url).returncode, 2)

    def test_env_server(self):
        out = self.cli("list", "--limit", "1", "--json", server=False,
                       env={"CABLESSAIL_SERVER": self.server.url, "CABLESSAIL_TOKEN": "t"})
        self.assertEqual(out.returncode, 0, out.stderr)
        self.assertIn("items", json.loads(out.stdout))


class TlsTeamServer(unittest.TestCase):
    """A TLS server with a self-signed certificate made here, auth required and a submission
    limit of one job per two seconds (burst 1), so a second submission is a 429 with
    Retry-After: 2."""

    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.TemporaryDirectory()
        cls.cert, key = self_signed_cert(cls.dir.name)
        cls.server = LiveServer("--auth", "required", "--tls-cert", cls.cert, "--tls-key", key,
                                "--submit-rate-per-s", "0.5", "--submit-burst", "1")
        cls.request = os.path.join(cls.dir.name, "job.json")
        with open(cls.request, "w") as f:
            json.dump(BOOM, f)

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()
        cls.dir.cleanup()

    def test_self_signed_certificate_needs_cacert(self):
        self.assertTrue(self.server.url.startswith("https://"))
        token = self.server.create_token("tls-reader", role="reader")
        refused = run_cli(["list", "--token", token], self.server.url)
        self.assertEqual(refused.returncode, 1)
        self.assertIn("SSLServerVerification", refused.stderr)
        self.assertIn("--cacert", refused.stderr)
        out = run_cli(["list", "--json", "--token", token, "--cacert", self.cert], self.server.url)
        self.assertEqual(out.returncode, 0, out.stderr)
        self.assertEqual(json.loads(out.stdout)["items"], [])
        env = run_cli(["list", "--json"], False, env={
            "CABLESSAIL_SERVER": self.server.url, "CABLESSAIL_TOKEN": token,
            "CABLESSAIL_CACERT": self.cert})
        self.assertEqual(env.returncode, 0, env.stderr)
        no_token = run_cli(["list", "--cacert", self.cert], self.server.url)
        self.assertEqual(no_token.returncode, 2)  # 401 from the server, so TLS worked
        self.assertIn("401", no_token.stderr)
        missing = run_cli(["list", "--cacert", os.path.join(self.dir.name, "nope.pem")],
                          self.server.url)
        self.assertEqual(missing.returncode, 2)
        self.assertIn("nope.pem", missing.stderr)

    def test_submission_over_the_rate_waits_retry_after(self):
        token = self.server.create_token("tls-writer")
        args = ["submit", self.request, "--token", token, "--cacert", self.cert]
        first = run_cli(args, self.server.url)
        self.assertEqual(first.returncode, 0, first.stderr)
        start = time.monotonic()
        second = run_cli(args, self.server.url)
        elapsed = time.monotonic() - start
        self.assertEqual(second.returncode, 0, second.stderr)
        self.assertIn("429 from the server, retry 1 of 3 in 2 s", second.stderr)
        self.assertGreaterEqual(elapsed, 1.9)
        self.assertNotEqual(json.loads(first.stdout)["id"], json.loads(second.stdout)["id"])


class RetryStub(unittest.TestCase):
    """503 answers (the database cannot be written now) from a scripted stub."""

    JOB = {"id": "j1", "kind": "boom_statics", "state": "queued", "progress": 0, "tags": []}

    def test_503_is_retried_after_retry_after(self):
        with StubServer([unavailable("1"), unavailable("1"), (200, {}, self.JOB)]) as stub:
            out = run_cli(["get", "j1", "--json"], stub.url)
        self.assertEqual(out.returncode, 0, out.stderr)
        self.assertEqual(json.loads(out.stdout)["id"], "j1")
        times = [t for _, _, t in stub.requests]
        self.assertEqual(len(times), 3)
        self.assertTrue(all(b - a >= 0.95 for a, b in zip(times, times[1:])), times)

    def test_retries_are_bounded(self):
        with StubServer([unavailable("1")]) as stub:
            out = run_cli(["get", "j1"], stub.url)
        self.assertEqual(out.returncode, 1)  # a 5xx: the server failed
        self.assertEqual(len(stub.requests), 4)  # the request and three retries
        self.assertIn("database cannot be written", out.stderr)

    def test_a_long_retry_after_is_not_waited_for(self):
        start = time.monotonic()
        with StubServer([unavailable("3600")]) as stub:
            out = run_cli(["submit", "-"], stub.url, stdin=json.dumps(BOOM))
        self.assertEqual(out.returncode, 1)
        self.assertEqual(len(stub.requests), 1)
        self.assertLess(time.monotonic() - start, 30)


if __name__ == "__main__":
    unittest.main()

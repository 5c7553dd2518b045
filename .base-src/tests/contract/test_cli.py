"""The command-line client (`cablessail submit|get|list|result|cancel|watch`) against a live
server: outputs, --table/--csv, filters, exit codes as `cablessail run`'s, env variables."""

import csv
import io
import json
import os
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from live_server import LiveServer, binary  # noqa: E402

BOOM = {"kind": "boom_statics", "tags": ["cli"],
        "spec": {"boom": {"preset": "solar_cruiser"}, "model": "ccsub",
                 "tendons": [{"routing": "direct", "angle_deg": 0, "tension_n": 84.5198}]}}
SWEEP = {"kind": "tension_sweep",
         "spec": {"boom": {"preset": "solar_cruiser"}, "tension_n": {"from": 0, "to": 80, "points": 5}}}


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
        e = dict(os.environ)
        e.pop("CABLESSAIL_SERVER", None)
        e.pop("CABLESSAIL_TOKEN", None)
        e.update(env or {})
        cmd = [binary()] + list(args)
        if server is not False:
            cmd += ["--server", server or self.server.url]
        return subprocess.run(cmd, capture_output=True, text=True, env=e, input=stdin, timeout=120)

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

    def test_submit_get_result_list(self):
        out = self.cli("submit", "-", stdin=json.dumps(BOOM))
        self.assertEqual(out.returncode, 0, out.stderr)
        job = json.loads(out.stdout)
        watched = self.cli("watch", job["id"])
        self.assertEqual(watched.returncode, 0, watched.stderr)
        self.assertEqual(json.loads(watched.stdout)["state"], "succeeded")
        got = json.loads(self.cli("get", job["id"]).stdout)
        self.assertEqual(got["id"], job["id"])
        result = json.loads(self.cli("result", job["id"]).stdout)
        self.assertEqual(result["spec_hash"], got["spec_hash"])
        listed = json.loads(self.cli("list", "--tag", "cli", "--state", "succeeded",
                                     "--limit", "100").stdout)
        self.assertIn(job["id"], [j["id"] for j in listed["items"]])

    def test_result_table_csv(self):
        result = json.loads(self.cli("submit", self.file(SWEEP), "--wait").stdout)
        sweep_id = json.loads(self.cli("list", "--kind", "tension_sweep", "--limit", "1")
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

    def test_exit_codes(self):
        invalid = dict(BOOM, spec={"boom": {"preset": "solar_cruiser", "length_m": -1}})
        out = self.cli("submit", self.file(invalid))
        self.assertEqual(out.returncode, 2)
        self.assertIn("/spec/boom/length_m", out.stderr)
        self.assertEqual(self.cli("get", "nope").returncode, 2)
        self.assertEqual(self.cli("frobnicate").returncode, 2)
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
        out = self.cli("list", "--limit", "1", server=False,
                       env={"CABLESSAIL_SERVER": self.server.url, "CABLESSAIL_TOKEN": "t"})
        self.assertEqual(out.returncode, 0, out.stderr)
        self.assertIn("items", json.loads(out.stdout))


if __name__ == "__main__":
    unittest.main()

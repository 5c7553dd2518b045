"""GET /metrics from a live server that has served requests and run jobs: `promtool check metrics`
(Debian package prometheus) finds no problem, and the series a Prometheus user expects are there:
job-duration buckets to hours, request latency histograms by route, process metrics, build info."""

import json
import os
import re
import shutil
import subprocess
import sys
import time
import unittest
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from live_server import LiveServer  # noqa: E402

JOB = {"kind": "poly_fit", "spec": {"x": [0, 1, 2, 3], "y": {"a": [1, 3, 5, 7]}, "orders": [1]}}


def get(url):
    with urllib.request.urlopen(url) as r:
        return r.read().decode()


class MetricsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.server = LiveServer("--workers", "1")
        req = urllib.request.Request(cls.server.url + "/v1/jobs", data=json.dumps(JOB).encode(),
                                     headers={"Content-Type": "application/json"})
        with urllib.request.urlopen(req) as r:
            job_id = json.load(r)["id"]
        for _ in range(200):
            if json.loads(get(cls.server.url + "/v1/jobs/" + job_id))["state"] == "succeeded":
                break
            time.sleep(0.02)
        get(cls.server.url + "/healthz")
        cls.text = get(cls.server.url + "/metrics")

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()

    def test_promtool_is_clean(self):
        promtool = shutil.which("promtool")
        if promtool is None:
            if os.environ.get("CI"):
                self.fail("promtool missing: scripts/install-deps.sh installs Debian's prometheus")
            self.skipTest("promtool not installed (Debian package prometheus)")
        out = subprocess.run([promtool, "check", "metrics"], input=self.text, text=True,
                             capture_output=True)
        self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
        self.assertEqual(out.stdout.strip() + out.stderr.strip(), "")

    def test_expected_series(self):
        t = self.text
        self.assertIn('cablessail_job_duration_seconds_bucket{kind="poly_fit",state="succeeded",'
                      'le="14400"} 1', t)
        self.assertRegex(t, r'cablessail_http_request_duration_seconds_bucket\{route="/v1/jobs/'
                            r'\{id\}",method="GET",le="\+Inf"\} [1-9]')
        self.assertRegex(t, r'cablessail_http_request_duration_seconds_count\{route="/v1/jobs",'
                            r'method="POST"\} 1')
        for name in ("process_resident_memory_bytes", "process_open_fds", "process_threads",
                     "process_cpu_seconds_total", "process_start_time_seconds"):
            m = re.search(r"^%s (\S+)$" % name, t, re.M)
            self.assertIsNotNone(m, name)
            self.assertGreater(float(m.group(1)), 0, name)
        self.assertRegex(t, r'cablessail_build_info\{version="[^"]+",.*\} 1')

    def test_histogram_buckets_are_cumulative(self):
        by_series = {}
        for name, labels, le, value in re.findall(
                r'^(\w+)_bucket\{(.*),le="([^"]+)"\} (\d+)$', self.text, re.M):
            by_series.setdefault((name, labels), []).append(int(value))
        self.assertTrue(by_series)
        for key, values in by_series.items():
            self.assertEqual(values, sorted(values), key)


if __name__ == "__main__":
    unittest.main()

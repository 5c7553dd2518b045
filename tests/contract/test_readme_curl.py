"""Runs the curl lines of README.md's "Walk-through with curl" verbatim against a live server.

The commands are taken from the README at test time, so the test follows the README. Each line
runs in bash unchanged; a `curl` shell function in front of it only points `localhost:8080` at
the test server's port and appends the status code and time to curl's output. Run twice: with
workers (the job finishes: result 200, cancel 409) and accept-only (the job stays queued:
result 409, cancel 200). Every line must answer within 2 s (a bodiless POST used to hang 5 s)."""

import json
import os
import re
import subprocess
import sys
import tempfile
import time
import unittest
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from live_server import ROOT, LiveServer  # noqa: E402

WRAPPER = r'''
curl() {
  local args=()
  for a in "$@"; do args+=("${a//localhost:8080/127.0.0.1:$CABLESSAIL_TEST_PORT}"); done
  command curl "${args[@]}" -w '\n@@status=%{http_code} time=%{time_total}\n'
}
'''


def readme_commands():
    text = open(os.path.join(ROOT, "README.md"), encoding="utf-8").read()
    section = text.split("## Walk-through with curl", 1)[1]
    block = re.search(r"```sh\n(.*?)```", section, re.S).group(1)
    commands, current = [], ""
    for line in block.splitlines():
        if not current and (not line.strip() or line.lstrip().startswith("#")):
            continue
        current += ("\n" if current else "") + line
        if current.count("'") % 2 == 0:  # a quoted body spans lines until its quote closes
            commands.append(current)
            current = ""
    return commands


def expected_status(command, workers):
    """What the README says each line answers."""
    if "Idempotency-Key" in command:
        return 202
    if "-X POST" in command and "/cancel" in command:
        return 409 if workers else 200  # finished → 409; queued → cancelled now
    if "/v1/jobs -H" in command:
        return 202
    if command.rstrip().endswith("/result"):
        return 200 if workers else 409
    return 200


def wait_finished(url, job_id):
    for _ in range(200):
        with urllib.request.urlopen(url + "/v1/jobs/" + job_id) as r:
            if json.load(r)["state"] not in ("queued", "running"):
                return
        time.sleep(0.05)
    raise AssertionError("job %s did not finish" % job_id)


class ReadmeCurlTest(unittest.TestCase):
    def run_walkthrough(self, workers):
        commands = readme_commands()
        self.assertGreaterEqual(len(commands), 8, "README walk-through not found")
        self.assertTrue(any("-X POST" in c and "/cancel" in c for c in commands))
        extra = [] if workers else ["--workers", "0"]
        with LiveServer(*extra) as server, tempfile.TemporaryDirectory() as cwd:
            submit = next(c for c in commands if "-si localhost:8080/v1/jobs" in c)
            body = re.search(r"-d '(.*)'", submit, re.S).group(1)
            with open(os.path.join(cwd, "job.json"), "w") as f:
                f.write(body)
            env = dict(os.environ, CABLESSAIL_TEST_PORT=str(server.port), ID="")
            for command in commands:
                if workers and env["ID"] and command.rstrip().endswith("/result"):
                    wait_finished(server.url, env["ID"])  # the README reads it once it is done
                with self.subTest(command=command.splitlines()[0], workers=workers):
                    out = subprocess.run(["bash", "-c", WRAPPER + command], cwd=cwd, env=env,
                                         capture_output=True, text=True, timeout=30)
                    self.assertEqual(out.returncode, 0, out.stderr)
                    m = re.search(r"@@status=(\d+) time=([0-9.]+)", out.stdout)
                    self.assertIsNotNone(m, out.stdout)
                    status, seconds = int(m.group(1)), float(m.group(2))
                    self.assertEqual(status, expected_status(command, workers), out.stdout)
                    self.assertLess(seconds, 2.0, "slow answer: " + out.stdout)
                    loc = re.search(r"^Location: /v1/jobs/(\S+)", out.stdout, re.M)
                    if loc:
                        env["ID"] = loc.group(1)
                    # text mode turned CRLF into LF: headers (curl -i) end at the first blank line
                    payload = out.stdout[:m.start()].split("\n\n", 1)[-1]
                    json.loads(payload)  # every answer is JSON (a job, a list or a problem)
                    if "$ID" in command:
                        self.assertTrue(env["ID"], "no job id yet for: " + command)

    def test_walkthrough_with_workers(self):
        self.run_walkthrough(workers=True)

    def test_walkthrough_accept_only(self):
        self.run_walkthrough(workers=False)


if __name__ == "__main__":
    unittest.main()

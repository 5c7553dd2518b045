"""Runs the walk-through of docs/api.md ("## Walk-through with curl") command by command against a
live server, checking the status each curl line answers and how fast.

The commands are taken from the page at test time, so the test follows the docs. Each command
runs in its own bash, unchanged but for `localhost:8080`, which a `curl` shell function points at
the test server's port; it also reports every answer's status code and time on stderr. Variables
a command sets (`ID=$(...)`) are carried to the next. Run twice: with workers (the job finishes:
result 200) and accept-only (`--workers 0`: the job stays queued, the result is a 409 and the
wait loop is left out). Every curl call must answer within 2 s (a bodiless POST used to hang 5 s).
tests/contract/test_docs_commands.py runs the same block as one script, with every other block
of the docs."""

import os
import re
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from live_server import ROOT, LiveServer  # noqa: E402

PAGE = os.path.join(ROOT, "docs", "api.md")
SECTION = "## Walk-through with curl"

WRAPPER = r'''
curl() {
  local args=()
  for a in "$@"; do args+=("${a//localhost:8080/127.0.0.1:$CABLESSAIL_TEST_PORT}"); done
  command curl "${args[@]}" -w '%{stderr}@@status=%{http_code} time=%{time_total}\n'
}
'''


def walkthrough_commands():
    text = open(PAGE, encoding="utf-8").read()
    section = text.split(SECTION, 1)[1]
    block = re.search(r"```sh\n(.*?)```", section, re.S).group(1)
    commands, current, heredoc = [], "", None
    for line in block.splitlines():
        if not current and (not line.strip() or line.lstrip().startswith("#")):
            continue
        current += ("\n" if current else "") + line
        if heredoc:
            if line.strip() == heredoc:
                heredoc = None
            else:
                continue
        else:
            m = re.search(r"<<'?(\w+)'?", line)
            if m:
                heredoc = m.group(1)
                continue
        if line.endswith("\\") or current.count("'") % 2:
            continue  # a continued line, or a quoted body spanning lines until its quote closes
        commands.append(current)
        current = ""
    return commands


def expected_statuses(command, workers, seen):
    """What the docs say each curl call of a command answers (None: not checked)."""
    if "Idempotency-Key" in command:
        seen["idem"] = seen.get("idem", 0) + 1
        return [202 if seen["idem"] == 1 else 200]  # the replay gives the same job
    if "-X POST" in command and "/cancel" in command:
        return [(200, 202)] if workers else [200]  # queued → 200, running → 202
    if "/v1/jobs -H" in command:
        return [202]
    if "/result" in command:
        return [200] if workers else [409]
    if command.startswith("while "):
        return None  # a wait loop: every call a 200
    if "curl" not in command:
        return []
    return [200]


def assigned_names(commands):
    names = set()
    for c in commands:
        names.update(re.findall(r"^([A-Za-z_][A-Za-z0-9_]*)=", c, re.M))
    return sorted(names)


class WalkthroughCurlTest(unittest.TestCase):
    def run_walkthrough(self, workers):
        commands = walkthrough_commands()
        self.assertGreaterEqual(len(commands), 10, "walk-through not found in docs/api.md")
        self.assertTrue(any("-X POST" in c and "/cancel" in c for c in commands))
        self.assertTrue(any(c.startswith("ID=$(curl") for c in commands))
        extra = [] if workers else ["--workers", "0"]
        names = assigned_names(commands)
        with LiveServer(*extra) as server, tempfile.TemporaryDirectory() as cwd:
            state = os.path.join(cwd, ".state.sh")
            open(state, "w").close()
            env = dict(os.environ, CABLESSAIL_TEST_PORT=str(server.port))
            seen = {}
            for command in commands:
                if not workers and command.startswith("while "):
                    continue  # accept-only: the job stays queued; waiting would never end
                expected = expected_statuses(command, workers, seen)
                script = (WRAPPER + "source %s\n" % state + command +
                          "\n__rc=$?; declare -p %s 2>/dev/null > %s; exit $__rc\n"
                          % (" ".join(names), state))
                with self.subTest(command=command.splitlines()[0], workers=workers):
                    out = subprocess.run(["bash", "-c", script], cwd=cwd, env=env,
                                         capture_output=True, text=True, timeout=60)
                    calls = [(int(s), float(t)) for s, t in
                             re.findall(r"@@status=(\d+) time=([0-9.]+)", out.stderr)]
                    for status, seconds in calls:
                        self.assertLess(seconds, 2.0, "slow answer: %s" % out.stderr)
                    if expected is None:
                        self.assertEqual(out.returncode, 0, out.stderr)
                        self.assertTrue(calls and all(s == 200 for s, _ in calls), out.stderr)
                        continue
                    self.assertEqual(len(calls), len(expected), out.stderr)
                    for (status, _), want in zip(calls, expected):
                        allowed = want if isinstance(want, tuple) else (want,)
                        self.assertIn(status, allowed, out.stdout + out.stderr)
                    if all(s < 400 for s, _ in calls):
                        self.assertEqual(out.returncode, 0, out.stderr)
                    if "$ID" in command:
                        self.assertIn("declare -- ID=", open(state).read(),
                                      "no job id yet for: " + command)

    def test_walkthrough_with_workers(self):
        self.run_walkthrough(workers=True)

    def test_walkthrough_accept_only(self):
        self.run_walkthrough(workers=False)


if __name__ == "__main__":
    unittest.main()

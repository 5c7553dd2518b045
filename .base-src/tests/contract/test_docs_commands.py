"""Runs every ```sh block of README.md and docs/**/*.md, as a user pastes them, against a server.

Each page gets its own `cablessail serve` (a fresh SQLite file, a free port, workers on) and its
own working directory, and its blocks run in order in one bash, as one terminal would run them
top to bottom: a variable one block sets (`ID=$(curl ... | jq -r .id)`) is there for the next.
The working directory holds links to the repository's top-level entries, so `schemas/...`,
`clients/...` and `deploy/...` resolve, and `build-serve/cablessail` and `build/cablessail` both
name the binary under test; files the docs write (`job.json`, `curve.csv`) stay in it.

A page fails on the first command that exits non-zero (`set -e -o pipefail`) or on a curl whose
HTTP status is 400 or more, unless that curl asks for `%{http_code}` itself (the docs then check
the status they expect, e.g. `test "$(curl -s -o /dev/null -w '%{http_code}' ...)" = 409`).
Before running, the text is rewritten only to reach the test's servers:
`localhost:8080` / `127.0.0.1:8080` → the page's server, `8443` (the TLS server team.md starts)
→ another free port, and `--host 0.0.0.0` → `--host 127.0.0.1`. `CABLESSAIL_SERVER` and
`CABLESSAIL_DB` are set to the page's server and its database file. With CABLESSAIL_DOCS_OUTPUT=DIR
each page's output is kept in DIR, to compare with what the page says.

Blocks that need what a test cannot start say so in their fence, ```sh skip-test: REASON, and
are counted and listed with their reasons. Blocks that show syntax or output are ```text or
```json and are not run. The structure is checked too: every relative link resolves inside the
repository, no link or URL leaves it, and README.md stays within 250 lines."""

import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from live_server import ROOT, LiveServer, binary  # noqa: E402

FENCE = re.compile(r"^```([^\n`]*)\n(.*?)^```[ \t]*$", re.S | re.M)
PAGE_TIMEOUT_S = 300

PRELUDE = r'''
set -eE -o pipefail
trap 'echo "@@failed: block $__BLOCK (line $__BLOCK_LINE of the page), exit $?, at: $BASH_COMMAND" >&2' ERR
curl() {
  local hdr rc=0 status
  hdr=$(mktemp)
  command curl -D "$hdr" "$@" || rc=$?
  status=$(awk '/^HTTP\//{s=$2} END{print s}' "$hdr")
  rm -f "$hdr"
  echo "${status:-000} $*" >> "$__CURL_LOG"
  if [ $rc -ne 0 ]; then echo "@@curl exited $rc (HTTP ${status:-none}): curl $*" >&2; return $rc; fi
  case "$*" in *'%{http_code}'*) return 0 ;; esac
  if [ -n "$status" ] && [ "$status" -ge 400 ]; then
    echo "@@unexpected HTTP $status: curl $*" >&2; return 22
  fi
}
'''


def read(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


def pages():
    found = [os.path.join(ROOT, "README.md")]
    for base, _dirs, files in os.walk(os.path.join(ROOT, "docs")):
        found += [os.path.join(base, f) for f in files if f.endswith(".md")]
    return sorted(found)


def blocks(path):
    """[(line, info, body)] of every fenced block of a page."""
    text = read(path)
    return [(text.count("\n", 0, m.start()) + 1, m.group(1).strip(), m.group(2))
            for m in FENCE.finditer(text)]


def shell_blocks(path):
    """(runnable [(line, body)], skipped [(line, reason)]) of a page's ```sh blocks."""
    run, skipped = [], []
    for line, info, body in blocks(path):
        words = info.split(None, 1)
        if not words or words[0] != "sh":
            continue
        rest = words[1] if len(words) > 1 else ""
        if rest.startswith("skip-test:"):
            skipped.append((line, rest[len("skip-test:"):].strip()))
        elif rest:
            raise AssertionError("%s:%d: unknown fence info %r (use ```sh or ```sh skip-test: "
                                 "REASON)" % (path, line, info))
        else:
            run.append((line, body))
    return run, skipped


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def rewrite(body, port, tls_port):
    body = body.replace("localhost:8080", "127.0.0.1:%d" % port)
    body = body.replace("127.0.0.1:8080", "127.0.0.1:%d" % port)
    body = re.sub(r"\b8443\b", str(tls_port), body)
    return body.replace("--host 0.0.0.0", "--host 127.0.0.1")


def work_dir():
    """A directory that looks like the repository's root to the docs' commands."""
    cwd = tempfile.mkdtemp(prefix="cablessail-docs-")
    for name in os.listdir(ROOT):
        if name.startswith(".") or name.startswith("build"):
            continue
        os.symlink(os.path.join(ROOT, name), os.path.join(cwd, name))
    for build in ("build", "build-serve"):
        os.mkdir(os.path.join(cwd, build))
        os.symlink(binary(), os.path.join(cwd, build, "cablessail"))
    return cwd


def web_root(tmp):
    """The built dashboard when there is one, else a stand-in page (the C++ stage of the test
    command runs before the dashboard is built)."""
    dist = os.path.join(ROOT, "web", "dist")
    if os.path.isfile(os.path.join(dist, "index.html")):
        return dist
    stub = os.path.join(tmp, "web-root")
    os.makedirs(stub)
    with open(os.path.join(stub, "index.html"), "w") as f:
        f.write("<!doctype html><title>cablessail</title>\n")
    return stub


class DocsCommandsTest(unittest.TestCase):
    def run_page(self, path, runnable):
        tmp = tempfile.mkdtemp(prefix="cablessail-docs-root-")
        cwd = work_dir()
        try:
            with LiveServer("--web-root", web_root(tmp)) as server:
                db = os.path.join(server.dir, "jobs.db")
                tls_port = free_port()
                script = [PRELUDE]
                for i, (line, body) in enumerate(runnable, 1):
                    script.append("__BLOCK=%d; __BLOCK_LINE=%d\n" % (i, line))
                    script.append(rewrite(body, server.port, tls_port))
                script.append('echo "@@done $__BLOCK"\n')
                curl_log = os.path.join(tmp, "curl.log")
                env = dict(os.environ, CABLESSAIL_SERVER=server.url, CABLESSAIL_DB=db,
                           __CURL_LOG=curl_log)
                env.pop("CABLESSAIL_TOKEN", None)
                start = time.monotonic()
                proc = subprocess.Popen(["bash", "-c", "".join(script)], cwd=cwd, env=env,
                                        stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                        text=True, start_new_session=True)
                try:
                    out, err = proc.communicate(timeout=PAGE_TIMEOUT_S)
                except subprocess.TimeoutExpired:
                    os.killpg(proc.pid, signal.SIGKILL)
                    out, err = proc.communicate()
                    self.fail("%s: timed out after %d s\n%s\n%s" % (path, PAGE_TIMEOUT_S,
                                                                    out[-3000:], err[-3000:]))
                finally:
                    try:  # what the page left running (team.md's TLS server)
                        os.killpg(proc.pid, signal.SIGTERM)
                    except ProcessLookupError:
                        pass
                seconds = time.monotonic() - start
                keep = os.environ.get("CABLESSAIL_DOCS_OUTPUT")  # a folder for each page's output
                if keep:
                    os.makedirs(keep, exist_ok=True)
                    name = os.path.relpath(path, ROOT).replace(os.sep, "_")
                    with open(os.path.join(keep, name + ".out"), "w") as f:
                        f.write(out + "\n--- stderr\n" + err)
                calls = read(curl_log).splitlines() if os.path.exists(curl_log) else []
                self.assertEqual(proc.returncode, 0, "%s failed:\n--- stdout (end)\n%s\n"
                                 "--- stderr (end)\n%s" % (os.path.relpath(path, ROOT),
                                                           out[-4000:], err[-4000:]))
                self.assertIn("@@done %d" % len(runnable), out)
                return len(calls), seconds
        finally:
            shutil.rmtree(cwd, ignore_errors=True)
            shutil.rmtree(tmp, ignore_errors=True)

    def test_every_sh_block_runs(self):
        ran = skipped = calls = 0
        reasons = []
        for path in pages():
            runnable, skip = shell_blocks(path)
            rel = os.path.relpath(path, ROOT)
            skipped += len(skip)
            reasons += ["%s:%d: %s" % (rel, line, why) for line, why in skip]
            if not runnable:
                continue
            with self.subTest(page=rel):
                n, seconds = self.run_page(path, runnable)
                ran += len(runnable)
                calls += n
                sys.stderr.write("  %-28s %2d blocks, %3d curl calls, %5.1f s\n"
                                 % (rel, len(runnable), n, seconds))
        sys.stderr.write("docs commands: %d sh blocks run (%d curl calls), %d skipped:\n"
                         % (ran, calls, skipped))
        for r in reasons:
            sys.stderr.write("  skipped " + r + "\n")
        self.assertGreaterEqual(ran, 20)
        for r in reasons:
            self.assertNotEqual(r.rsplit(": ", 1)[-1], "", "a skip needs a reason: " + r)


LINK = re.compile(r"\]\(([^)\s]+)\)")
URL = re.compile(r"\b(?:https?|ftp)://([^/\s`'\")]+)")
LOCAL_HOSTS = ("127.0.0.1", "localhost", "[::1]")


class DocsStructureTest(unittest.TestCase):
    def test_readme_is_short(self):
        lines = read(os.path.join(ROOT, "README.md")).count("\n")
        self.assertLessEqual(lines, 250)

    def test_links_stay_inside_the_repository(self):
        root = os.path.realpath(ROOT)
        for path in pages():
            text = read(path)
            rel = os.path.relpath(path, ROOT)
            for m in LINK.finditer(text):
                target = m.group(1)
                with self.subTest(page=rel, link=target):
                    self.assertNotRegex(target, r"^[a-z]+:", "a link out of the repository")
                    file_part = target.split("#", 1)[0]
                    if not file_part:
                        continue
                    resolved = os.path.realpath(os.path.join(os.path.dirname(path), file_part))
                    self.assertTrue(resolved.startswith(root + os.sep), "leaves the repository")
                    self.assertTrue(os.path.exists(resolved), "no such file")
            for m in URL.finditer(text):
                host = m.group(1).split(":")[0] if not m.group(1).startswith("[") else "[::1]"
                with self.subTest(page=rel, url=m.group(0)):
                    self.assertIn(host, LOCAL_HOSTS, "a URL to a host outside this machine")
            # Paths in the text are read from the repository's root (where the commands run);
            # ../build/cablessail is the binary seen from web/ (`cd web && ...`).
            for m in re.finditer(r"(?:\.\./)+[\w./-]+", re.sub(r"\[[^\]]*\]\([^)\s]+\)", "", text)):
                with self.subTest(page=rel, path=m.group(0)):
                    if m.group(0).startswith("../build/"):
                        continue
                    resolved = os.path.realpath(os.path.join(ROOT, m.group(0)))
                    self.assertTrue(resolved.startswith(root + os.sep), "outside the repository")

    def test_every_sh_fence_is_known(self):
        for path in pages():
            shell_blocks(path)  # raises on an unknown fence info


if __name__ == "__main__":
    unittest.main()

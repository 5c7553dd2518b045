"""A client of the cablessail HTTP API v1, standard library only (Python 3.8+).

    from cablessail_client import Client
    c = Client()                      # CABLESSAIL_SERVER / CABLESSAIL_TOKEN / CABLESSAIL_CACERT
    job = c.submit("tension_sweep", {"boom": {"preset": "solar_cruiser"},
                   "tension_n": {"from": 0, "to": 85, "points": 5}})
    job = c.wait(job)                 # ETag + If-None-Match, honours Retry-After
    result = c.result(job)
    rows = c.table(result, "/sweeps/0/table")     # list of dicts (or c.table_csv(...))

Install it with `pip install ./clients/python` in a venv (docs/api.md#python-client), or put
clients/python on sys.path.

TLS: https servers are verified against the system's CAs, or only against `cafile=` (else
$CABLESSAIL_CACERT), e.g. the self-signed cert.pem of a team server (docs/team.md).

Retries: a 429 (over the submission rate) or 503 (the database cannot be written now) means the
server did nothing, so every request is sent again after the answer's Retry-After (1 s when
absent), at most `retries=3` times; a Retry-After over `max_retry_wait_s=60` is not waited for.
Then the answer is raised.

Errors are exceptions carrying the server's RFC 9457 problem: ValidationError (422, with
.errors = [FieldError(path, message)]), Unauthorized (401), Forbidden (403), NotFound (404),
Conflict (409), PreconditionFailed (412, If-Match), RateLimited (429, .retry_after_s),
Unavailable (503/507, .retry_after_s), ApiError (any other 4xx/5xx; the base of all of them),
JobFailed (the job ended failed or cancelled), Unreachable (no answer, or TLS refused).
"""

import csv
import io
import json
import os
import ssl
import time
import urllib.error
import urllib.parse
import urllib.request

__all__ = ["Client", "ApiError", "ValidationError", "Unauthorized", "Forbidden", "NotFound",
           "Conflict", "PreconditionFailed", "RateLimited", "Unavailable", "JobFailed",
           "Unreachable", "FieldError", "resolve_pointer", "to_rows", "rows_to_csv"]

DEFAULT_SERVER = "http://127.0.0.1:8080"


class FieldError:
    """One entry of a problem's errors[]: a JSON pointer into the request and the rule broken."""

    def __init__(self, path, message):
        self.path, self.message = path, message

    def __repr__(self):
        return "FieldError(%r, %r)" % (self.path, self.message)

    def __eq__(self, other):
        return isinstance(other, FieldError) and (self.path, self.message) == (
            other.path, other.message)


class ApiError(Exception):
    """A non-2xx answer. .status, .problem (the dict), .reason, .errors (list of FieldError)."""

    def __init__(self, status, problem, headers=None):
        self.status = status
        self.headers = headers
        self.problem = problem if isinstance(problem, dict) else {"detail": str(problem)}
        self.reason = self.problem.get("reason")
        self.errors = [FieldError(e.get("path"), e.get("message"))
                       for e in self.problem.get("errors") or [] if isinstance(e, dict)]
        detail = self.problem.get("detail") or self.problem.get("title") or ""
        fields = "; ".join("%s %s" % (e.path, e.message) for e in self.errors)
        super().__init__("%d %s%s" % (status, detail, (" (" + fields + ")") if fields else ""))


class ValidationError(ApiError):
    """422: the request broke a rule; .errors names each field."""


class Unauthorized(ApiError):
    """401: no valid token (the server requires one)."""


class Forbidden(ApiError):
    """403: the token's role may not do this (or a state-changing request lacked the guard)."""


class NotFound(ApiError):
    """404: no such job, kind or route."""


class Conflict(ApiError):
    """409: the job is not in a state that allows it (e.g. no result yet)."""


class PreconditionFailed(ApiError):
    """412: the job changed since the ETag given as If-Match."""


class _RetryLater(ApiError):
    @property
    def retry_after_s(self):
        """The answer's Retry-After in seconds, or None."""
        return _seconds(self.headers.get("Retry-After") if self.headers else None)


class RateLimited(_RetryLater):
    """429: this token submits faster than the server's limit; .retry_after_s says when to."""


class Unavailable(_RetryLater):
    """503 (the database cannot be written now) or 507 (its disk is full); nothing was stored."""


class JobFailed(Exception):
    """The job ended failed or cancelled. .job is the job, .problem its error (or None)."""

    def __init__(self, job):
        self.job = job
        self.problem = job.get("error")
        self.reason = (self.problem or {}).get("reason", job.get("state"))
        super().__init__("job %s %s: %s" % (job.get("id"), job.get("state"),
                                            (self.problem or {}).get("detail", "")))


class Unreachable(Exception):
    """The server did not answer."""


_ERRORS = {401: Unauthorized, 403: Forbidden, 404: NotFound, 409: Conflict,
           412: PreconditionFailed, 422: ValidationError, 429: RateLimited, 503: Unavailable,
           507: Unavailable}
_UNSET = object()
_LIVE = ("queued", "running")


def resolve_pointer(document, pointer):
    """RFC 6901 JSON pointer ("/points/0/tension_n") into a parsed JSON document."""
    if pointer in ("", "/"):
        return document
    if not pointer.startswith("/"):
        raise ValueError("a JSON pointer starts with '/': %r" % pointer)
    value = document
    for token in pointer[1:].split("/"):
        token = token.replace("~1", "/").replace("~0", "~")
        if isinstance(value, list):
            value = value[int(token)]
        elif isinstance(value, dict):
            value = value[token]
        else:
            raise KeyError(pointer)
    return value


def to_rows(value, columns=None):
    """A JSON table as a list of dicts: {"columns": [...], "rows": [[...], ...]} (the kinds'
    tables), an array of objects (rows), an array of arrays (named by `columns`, else "0", "1",
    ...), an array of scalars, or an object of equal-length arrays (columns)."""
    if isinstance(value, dict) and isinstance(value.get("columns"), list) \
            and isinstance(value.get("rows"), list):
        columns = value["columns"]
        return [dict(zip(columns, row)) for row in value["rows"]]
    if isinstance(value, dict):
        columns = list(value)
        if not columns or not all(isinstance(value[c], list) for c in columns):
            raise ValueError("not a table: an object whose members are not all arrays")
        n = len(value[columns[0]])
        if any(len(value[c]) != n for c in columns):
            raise ValueError("not a table: columns of different lengths")
        return [{c: value[c][i] for c in columns} for i in range(n)]
    if isinstance(value, list) and value and all(isinstance(row, list) for row in value):
        width = max(len(row) for row in value)
        names = list(columns) if columns and len(columns) == width else [str(i) for i in range(width)]
        return [dict(zip(names, row)) for row in value]
    if isinstance(value, list):
        name = columns[0] if columns and len(columns) == 1 else "value"
        return [row if isinstance(row, dict) else {name: row} for row in value]
    raise ValueError("not a table: %s" % type(value).__name__)


def rows_to_csv(rows):
    """CSV text (RFC 4180) of a list of dicts; columns in first-seen order, nested values as JSON."""
    columns = []
    for row in rows:
        for key in row:
            if key not in columns:
                columns.append(key)
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([_cell(row.get(c)) for c in columns])
    return out.getvalue()


def _cell(v):
    if v is None:
        return ""
    if isinstance(v, (dict, list)):
        return json.dumps(v, separators=(",", ":"))
    return v


def _column_names(pointer, parent, width):
    """Names for an array of arrays at `pointer` (as `cablessail result --table` names them): the
    sibling "columns" of a ".../rows", else NAME[0], NAME[1], ... after the array's own name."""
    name = pointer.rsplit("/", 1)[-1].replace("~1", "/").replace("~0", "~") if pointer else ""
    if name == "rows" and isinstance(parent, dict) and isinstance(parent.get("columns"), list) \
            and len(parent["columns"]) == width:
        return list(parent["columns"])
    base = name or "value"
    return [base] if width == 1 else ["%s[%d]" % (base, i) for i in range(width)]


def _seconds(value):
    try:
        return float(value)
    except (TypeError, ValueError):
        return None


def _listed(value):
    """A filter given as one value or several (tag, where)."""
    return list(value) if isinstance(value, (list, tuple, set)) else [value]


class Client:
    """The API of one server. server: URL (else $CABLESSAIL_SERVER, else http://127.0.0.1:8080);
    token: bearer token (else $CABLESSAIL_TOKEN); cafile: PEM file of the CA to trust for https
    (else $CABLESSAIL_CACERT, else the system's CAs); retries / max_retry_wait_s: how often and
    how long a 429 or 503 is waited out (its Retry-After) before it is raised."""

    def __init__(self, server=None, token=None, timeout_s=60.0, cafile=None, retries=3,
                 max_retry_wait_s=60.0):
        self.server = (server or os.environ.get("CABLESSAIL_SERVER") or DEFAULT_SERVER).rstrip("/")
        self.token = token if token is not None else os.environ.get("CABLESSAIL_TOKEN")
        self.timeout_s = timeout_s
        self.cafile = cafile or os.environ.get("CABLESSAIL_CACERT") or None
        self.retries, self.max_retry_wait_s = retries, max_retry_wait_s
        self._tls = ssl.create_default_context(cafile=self.cafile) \
            if self.server.startswith("https:") else None

    # -- transport -------------------------------------------------------------------------
    def _request(self, method, path, body=None, headers=None, raw=False):
        """(status, headers, parsed body or None; the text when raw). Raises ApiError for 4xx/5xx
        after waiting out up to `retries` 429/503 answers."""
        attempt = 0
        while True:
            try:
                return self._send(method, path, body, headers, raw)
            except _RetryLater as e:
                wait_s = e.retry_after_s if e.headers and "Retry-After" in e.headers else 1.0
                if e.status not in (429, 503) or attempt >= self.retries or wait_s is None \
                        or wait_s > self.max_retry_wait_s:  # 507 (disk full) is not waited out
                    raise
                attempt += 1
                time.sleep(max(wait_s, 0.0))

    def _send(self, method, path, body, headers, raw):
        data = None
        # X-Requested-With: a POST without a JSON body needs it (the server's cross-site guard).
        hdrs = {"Accept": "text/csv" if raw else "application/json",
                "X-Requested-With": "cablessail-python"}
        if self.token:
            hdrs["Authorization"] = "Bearer " + self.token
        if body is not None:
            data = json.dumps(body).encode()
            hdrs["Content-Type"] = "application/json"
        hdrs.update(headers or {})
        req = urllib.request.Request(self.server + path, data=data, headers=hdrs, method=method)
        try:
            with urllib.request.urlopen(req, timeout=self.timeout_s, context=self._tls) as resp:
                text = resp.read()
                if raw:
                    return resp.status, resp.headers, text.decode("utf-8")
                return resp.status, resp.headers, (json.loads(text) if text else None)
        except urllib.error.HTTPError as e:
            text = e.read()
            if e.code == 304:
                return 304, e.headers, None
            try:
                problem = json.loads(text) if text else {}
            except ValueError:
                problem = {"detail": text.decode("utf-8", "replace")}
            raise _ERRORS.get(e.code, ApiError)(e.code, problem, e.headers) from None
        except urllib.error.URLError as e:
            hint = ""
            if isinstance(e.reason, ssl.SSLCertVerificationError):
                hint = " (pass the server's CA or self-signed certificate as cafile= or " \
                       "CABLESSAIL_CACERT)"
            raise Unreachable("cannot reach %s: %s%s" % (self.server, e.reason, hint)) from None

    @staticmethod
    def _id(job_or_id):
        return job_or_id["id"] if isinstance(job_or_id, dict) else str(job_or_id)

    @staticmethod
    def _query(params):
        pairs = [(k, v) for k, value in params for v in _listed(value) if v is not None]
        return ("?" + urllib.parse.urlencode(pairs)) if pairs else ""

    # -- jobs ------------------------------------------------------------------------------
    def submit(self, kind, spec, name=None, tags=None, idempotency_key=None):
        """POST /v1/jobs; returns the job (202 new, or 200 for an Idempotency-Key replay)."""
        body = {"kind": kind, "spec": spec}
        if name is not None:
            body["name"] = name
        if tags is not None:
            body["tags"] = list(tags)
        headers = {"Idempotency-Key": idempotency_key} if idempotency_key else None
        return self._request("POST", "/v1/jobs", body, headers)[2]

    def get(self, job, with_etag=False):
        """GET /v1/jobs/{id}: the job, or (job, ETag) with with_etag (for patch's if_match)."""
        _, headers, body = self._request("GET", "/v1/jobs/" + self._id(job))
        return (body, headers.get("ETag")) if with_etag else body

    def patch(self, job, name=_UNSET, tags=_UNSET, note=_UNSET, if_match=None):
        """PATCH /v1/jobs/{id}: set name, tags or note (None clears name or note); the edited
        job. if_match: an ETag (from get(job, with_etag=True)); the job changed since → 412,
        PreconditionFailed. Another user's job is a 403 (Forbidden) for a writer."""
        body = {k: v for k, v in (("name", name), ("tags", tags), ("note", note)) if v is not _UNSET}
        if "tags" in body:
            body["tags"] = list(body["tags"])
        headers = {"If-Match": if_match} if if_match else None
        return self._request("PATCH", "/v1/jobs/" + self._id(job), body, headers)[2]

    def request(self, job):
        """GET /v1/jobs/{id}/request: the job as a request `cablessail run` (or submit) takes."""
        return self._request("GET", "/v1/jobs/" + self._id(job) + "/request")[2]

    def compare(self, *jobs):
        """GET /v1/compare?ids=...: 2 to 10 jobs' spec differences (JSON pointers) and key numbers
        side by side."""
        if len(jobs) == 1 and isinstance(jobs[0], (list, tuple)):
            jobs = tuple(jobs[0])
        ids = ",".join(self._id(j) for j in jobs)
        return self._request("GET", "/v1/compare?" + urllib.parse.urlencode({"ids": ids}))[2]

    def list(self, state=None, kind=None, tag=None, name=None, created_by=None, project=None,
             spec_hash=None, sweep=None, where=None, order_by=None, view=None,
             created_after=None, created_before=None, finished_after=None, finished_before=None,
             limit=None, cursor=None):
        """One page of GET /v1/jobs: {"items": [...], "next_cursor": str|None}, newest first.
        Every filter of the server (docs/api.md#searching-jobs): tag and where take one value or
        a list (all must match); where is "<pointer into /spec or /result><op><value>", e.g.
        '/result/required_tension_n<90'; name is a substring; times are RFC 3339."""
        return self._request("GET", "/v1/jobs" + self._query([
            ("state", state), ("kind", kind), ("tag", tag), ("name", name),
            ("created_by", created_by), ("project", project), ("spec_hash", spec_hash),
            ("sweep", sweep), ("where", where), ("order_by", order_by), ("view", view),
            ("created_after", created_after), ("created_before", created_before),
            ("finished_after", finished_after), ("finished_before", finished_before),
            ("limit", limit), ("cursor", cursor)]))[2]

    def pages(self, **filters):
        """Every page of list(**filters), following next_cursor."""
        cursor = filters.pop("cursor", None)
        while True:
            page = self.list(cursor=cursor, **filters)
            yield page
            cursor = page.get("next_cursor")
            if not cursor:
                return

    def iter_jobs(self, **filters):
        """Every matching job, newest first, page after page."""
        for page in self.pages(**filters):
            yield from page["items"]

    def cancel(self, job):
        """POST /v1/jobs/{id}/cancel (no body); returns the job."""
        return self._request("POST", "/v1/jobs/" + self._id(job) + "/cancel")[2]

    def wait(self, job, timeout_s=None, on_progress=None):
        """Polls until the job has finished and returns it; raises JobFailed unless it succeeded.
        Sends If-None-Match with the last ETag (an unchanged job costs a 304) and sleeps as the
        server's Retry-After says. on_progress(job) is called on every change."""
        job_id = self._id(job)
        deadline = None if timeout_s is None else time.monotonic() + timeout_s
        etag, current = None, None
        while True:
            status, headers, body = self._request(
                "GET", "/v1/jobs/" + job_id, headers={"If-None-Match": etag} if etag else None)
            if status != 304:
                current, etag = body, headers.get("ETag")
                if on_progress:
                    on_progress(current)
            if current["state"] not in _LIVE:
                if current["state"] != "succeeded":
                    raise JobFailed(current)
                return current
            if deadline is not None and time.monotonic() > deadline:
                raise TimeoutError("job %s still %s after %s s" % (job_id, current["state"],
                                                                  timeout_s))
            time.sleep(_retry_after(headers))

    def as_completed(self, jobs, timeout_s=None):
        """Yields each of the jobs (documents or ids) once it has finished, in the order they
        finish, as its final document: succeeded, failed or cancelled (check ["state"]; nothing
        is raised for a failed job). Polls the unfinished ones with If-None-Match, sleeping the
        shortest Retry-After between rounds; TimeoutError after timeout_s."""
        pending = {self._id(j): None for j in jobs}  # id -> last ETag
        deadline = None if timeout_s is None else time.monotonic() + timeout_s
        while pending:
            sleep_s = 10.0
            for job_id in list(pending):
                etag = pending[job_id]
                status, headers, body = self._request(
                    "GET", "/v1/jobs/" + job_id,
                    headers={"If-None-Match": etag} if etag else None)
                if status != 304 and body["state"] not in _LIVE:
                    del pending[job_id]
                    yield body
                    continue
                if status != 304:
                    pending[job_id] = headers.get("ETag")
                sleep_s = min(sleep_s, _retry_after(headers))
            if not pending:
                return
            if deadline is not None and time.monotonic() > deadline:
                raise TimeoutError("%d job(s) still live after %s s: %s" % (
                    len(pending), timeout_s, ", ".join(pending)))
            time.sleep(sleep_s)

    def result(self, job):
        """GET /v1/jobs/{id}/result (Conflict if it has not succeeded)."""
        return self._request("GET", "/v1/jobs/" + self._id(job) + "/result")[2]

    def predict(self, job, columns, rows):
        """POST /v1/jobs/{id}/predict: what a succeeded nn_fk or fk_poly job's model predicts for
        `rows` (lists of numbers, one per name in `columns`, the model's inputs in any order; at
        most 10,000 rows). Returns {"job", "kind", "columns", "rows", "outside_training_range"
        (per row the input columns outside the training data's range; None when the model does
        not know it), "training_range"}. ValidationError names a wrong column, cell or row;
        Conflict if the job has not succeeded."""
        body = {"inputs": {"columns": list(columns), "rows": [list(r) for r in rows]}}
        return self._request("POST", "/v1/jobs/" + self._id(job) + "/predict", body)[2]

    def run(self, kind, spec, timeout_s=None, **submit_args):
        """submit + wait + result."""
        job = self.wait(self.submit(kind, spec, **submit_args), timeout_s=timeout_s)
        return self.result(job)

    def table(self, result_or_job, pointer):
        """A table inside a result (JSON pointer, e.g. "/sweeps/0/table") as a list of dicts.
        Takes a result, or a job (or its id) whose result is fetched. An array of arrays is named
        as `cablessail result --table` names it: ".../rows" by the sibling "columns", else
        NAME[0], NAME[1], ... ("/backbone_m" → backbone_m[0], backbone_m[1], backbone_m[2])."""
        is_job = not isinstance(result_or_job, dict) or "links" in result_or_job  # jobs have links
        result = self.result(result_or_job) if is_job else result_or_job
        value = resolve_pointer(result, pointer)
        columns = None
        if isinstance(value, list) and value and all(isinstance(r, list) for r in value):
            parent = resolve_pointer(result, pointer.rsplit("/", 1)[0]) if pointer.count("/") > 1 \
                else result
            columns = _column_names(pointer, parent, max(len(r) for r in value))
        elif isinstance(value, list) and value and not isinstance(value[0], dict):
            columns = _column_names(pointer, None, 1)
        return to_rows(value, columns)

    def table_csv(self, result_or_job, pointer):
        return rows_to_csv(self.table(result_or_job, pointer))

    # -- catalogue -------------------------------------------------------------------------
    def kinds(self):
        return self._request("GET", "/v1/kinds")[2]["items"]

    def kind(self, name):
        return self._request("GET", "/v1/kinds/" + name)[2]

    def presets(self):
        return self._request("GET", "/v1/presets")[2]

    def health(self):
        return self._request("GET", "/healthz")[2]

    def whoami(self):
        """GET /v1/whoami: the token's user, project and role."""
        return self._request("GET", "/v1/whoami")[2]

    # -- sweeps (docs/sweeps.md) -----------------------------------------------------------
    def sweep(self, kind, base, axes, mode="grid", collect=None, name=None, tags=None,
              **options):
        """POST /v1/sweeps {kind, base, axes, mode, collect}: one job per point of the axes,
        axes = [{"path": JSON pointer into the spec, "values": [...]} or {"path", "range"}],
        mode "grid" (product), "zip" or "sample"; collect = {column: JSON pointer into each
        result}; options: samples, seed, sampling, max_parallel, reuse. Returns the sweep
        resource (202, Location /v1/sweeps/{id})."""
        body = {"kind": kind, "base": base, "axes": axes, "mode": mode}
        if collect is not None:
            body["collect"] = collect
        if name is not None:
            body["name"] = name
        if tags is not None:
            body["tags"] = list(tags)
        body.update({k: v for k, v in options.items() if v is not None})
        return self._request("POST", "/v1/sweeps", body)[2]

    def get_sweep(self, sweep):
        return self._request("GET", "/v1/sweeps/" + self._id(sweep))[2]

    def list_sweeps(self, state=None, kind=None, tag=None, limit=None, cursor=None):
        """One page of GET /v1/sweeps (every filter it has): {"items", "next_cursor"}."""
        return self._request("GET", "/v1/sweeps" + self._query([
            ("state", state), ("kind", kind), ("tag", tag), ("limit", limit),
            ("cursor", cursor)]))[2]

    def iter_sweeps(self, **filters):
        """Every matching sweep, newest first, following next_cursor."""
        cursor = filters.pop("cursor", None)
        while True:
            page = self.list_sweeps(cursor=cursor, **filters)
            yield from page["items"]
            cursor = page.get("next_cursor")
            if not cursor:
                return

    def wait_sweep(self, sweep, timeout_s=None):
        """Polls GET /v1/sweeps/{id} until it is no longer queued or running."""
        deadline = None if timeout_s is None else time.monotonic() + timeout_s
        while True:
            status, headers, body = self._request("GET", "/v1/sweeps/" + self._id(sweep))
            if body.get("state") not in _LIVE:
                return body
            if deadline is not None and time.monotonic() > deadline:
                raise TimeoutError("sweep %s still %s" % (self._id(sweep), body.get("state")))
            time.sleep(_retry_after(headers))

    def cancel_sweep(self, sweep):
        """POST /v1/sweeps/{id}/cancel: queued children at once, running ones within a second."""
        return self._request("POST", "/v1/sweeps/" + self._id(sweep) + "/cancel")[2]

    def retry_sweep(self, sweep):
        """POST /v1/sweeps/{id}/retry: failed and cancelled children back in the queue."""
        return self._request("POST", "/v1/sweeps/" + self._id(sweep) + "/retry")[2]

    def extend_sweep(self, sweep, axes=None, samples=None):
        """POST /v1/sweeps/{id}/extend: new values for axes ([{"path", "values"}]) or more
        samples; only the new points run."""
        body = {}
        if axes is not None:
            body["axes"] = axes
        if samples is not None:
            body["samples"] = samples
        return self._request("POST", "/v1/sweeps/" + self._id(sweep) + "/extend", body)[2]

    def sweep_table(self, sweep):
        """GET /v1/sweeps/{id}/table as a list of dicts (one per point: axes + collected)."""
        return to_rows(self._request("GET", "/v1/sweeps/" + self._id(sweep) + "/table")[2])

    def sweep_table_csv(self, sweep):
        """GET /v1/sweeps/{id}/table.csv: the server's CSV text."""
        return self._request("GET", "/v1/sweeps/" + self._id(sweep) + "/table.csv", raw=True)[2]

    def sweep_statistics(self, sweep, column, above=None, below=None, equals=None,
                         quantiles=None):
        """GET /v1/sweeps/{id}/statistics?column=C[&above=X|&below=X|&equals=V][&quantiles=...]:
        statistics of one column of the sweep's table, over the points above, below or equal to
        a value if one is given (one of them); quantiles a list of probabilities or a
        comma-separated string."""
        if sum(v is not None for v in (above, below, equals)) > 1:
            raise ValueError("give at most one of above, below, equals")
        if isinstance(quantiles, (list, tuple)):
            quantiles = ",".join(str(q) for q in quantiles)
        if isinstance(equals, bool):
            equals = "true" if equals else "false"
        return self._request("GET", "/v1/sweeps/" + self._id(sweep) + "/statistics" + self._query([
            ("column", column), ("above", above), ("below", below), ("equals", equals),
            ("quantiles", quantiles)]))[2]


def _retry_after(headers):
    seconds = _seconds(headers.get("Retry-After", "0.5"))
    return 0.5 if seconds is None else min(max(seconds, 0.05), 10.0)

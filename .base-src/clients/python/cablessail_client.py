"""A client of the cablessail HTTP API v1, standard library only (Python 3.8+).

    from cablessail_client import Client
    c = Client()                                  # CABLESSAIL_SERVER / CABLESSAIL_TOKEN, or args
    job = c.submit("tension_sweep", {"boom": {"preset": "solar_cruiser"},
                   "tension_n": {"from": 0, "to": 85, "points": 5}})
    job = c.wait(job)                             # ETag + If-None-Match, honours Retry-After
    result = c.result(job)
    rows = c.table(result, "/sweeps/0/table")     # list of dicts (or c.table_csv(...))

Errors are exceptions carrying the server's RFC 9457 problem: ValidationError (422, with
.errors = [FieldError(path, message)]), NotFound (404), Conflict (409), ApiError (any other
4xx/5xx), JobFailed (the job ended failed or cancelled), Unreachable (no answer).
"""

import csv
import io
import json
import os
import time
import urllib.error
import urllib.parse
import urllib.request

__all__ = ["Client", "ApiError", "ValidationError", "NotFound", "Conflict", "JobFailed",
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

    def __init__(self, status, problem):
        self.status = status
        self.problem = problem if isinstance(problem, dict) else {"detail": str(problem)}
        self.reason = self.problem.get("reason")
        self.errors = [FieldError(e.get("path"), e.get("message"))
                       for e in self.problem.get("errors") or [] if isinstance(e, dict)]
        detail = self.problem.get("detail") or self.problem.get("title") or ""
        fields = "; ".join("%s %s" % (e.path, e.message) for e in self.errors)
        super().__init__("%d %s%s" % (status, detail, (" (" + fields + ")") if fields else ""))


class ValidationError(ApiError):
    """422: the request broke a rule; .errors names each field."""


class NotFound(ApiError):
    """404: no such job, kind or route."""


class Conflict(ApiError):
    """409: the job is not in a state that allows it (e.g. no result yet)."""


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


_ERRORS = {404: NotFound, 409: Conflict, 422: ValidationError}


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


def to_rows(value):
    """A JSON table as a list of dicts: {"columns": [...], "rows": [[...], ...]} (the kinds'
    tables), an array of objects (rows), an array of scalars, or an object of equal-length arrays
    (columns)."""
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
    if isinstance(value, list):
        return [row if isinstance(row, dict) else {"value": row} for row in value]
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


class Client:
    def __init__(self, server=None, token=None, timeout_s=60.0):
        self.server = (server or os.environ.get("CABLESSAIL_SERVER") or DEFAULT_SERVER).rstrip("/")
        self.token = token if token is not None else os.environ.get("CABLESSAIL_TOKEN")
        self.timeout_s = timeout_s

    # -- transport -------------------------------------------------------------------------
    def _request(self, method, path, body=None, headers=None):
        """(status, headers, parsed body or None). Raises ApiError for 4xx/5xx."""
        data = None
        # X-Requested-With: a POST without a JSON body needs it (the server's cross-site guard).
        hdrs = {"Accept": "application/json", "X-Requested-With": "cablessail-python"}
        if self.token:
            hdrs["Authorization"] = "Bearer " + self.token
        if body is not None:
            data = json.dumps(body).encode()
            hdrs["Content-Type"] = "application/json"
        hdrs.update(headers or {})
        req = urllib.request.Request(self.server + path, data=data, headers=hdrs, method=method)
        try:
            with urllib.request.urlopen(req, timeout=self.timeout_s) as resp:
                raw = resp.read()
                return resp.status, resp.headers, (json.loads(raw) if raw else None)
        except urllib.error.HTTPError as e:
            raw = e.read()
            if e.code == 304:
                return 304, e.headers, None
            try:
                problem = json.loads(raw) if raw else {}
            except ValueError:
                problem = {"detail": raw.decode("utf-8", "replace")}
            raise _ERRORS.get(e.code, ApiError)(e.code, problem) from None
        except urllib.error.URLError as e:
            raise Unreachable("cannot reach %s: %s" % (self.server, e.reason)) from None

    @staticmethod
    def _id(job_or_id):
        return job_or_id["id"] if isinstance(job_or_id, dict) else str(job_or_id)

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

    def get(self, job):
        return self._request("GET", "/v1/jobs/" + self._id(job))[2]

    def list(self, state=None, kind=None, tag=None, limit=None, cursor=None):
        """One page: {"items": [...], "next_cursor": str|None}."""
        params = {k: v for k, v in (("state", state), ("kind", kind), ("tag", tag),
                                    ("limit", limit), ("cursor", cursor)) if v is not None}
        query = ("?" + urllib.parse.urlencode(params)) if params else ""
        return self._request("GET", "/v1/jobs" + query)[2]

    def iter_jobs(self, **filters):
        """Every matching job, newest first, following next_cursor."""
        cursor = None
        while True:
            page = self.list(cursor=cursor, **filters)
            yield from page["items"]
            cursor = page.get("next_cursor")
            if not cursor:
                return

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
            if current["state"] not in ("queued", "running"):
                if current["state"] != "succeeded":
                    raise JobFailed(current)
                return current
            if deadline is not None and time.monotonic() > deadline:
                raise TimeoutError("job %s still %s after %s s" % (job_id, current["state"],
                                                                  timeout_s))
            time.sleep(_retry_after(headers))

    def result(self, job):
        """GET /v1/jobs/{id}/result (Conflict if it has not succeeded)."""
        return self._request("GET", "/v1/jobs/" + self._id(job) + "/result")[2]

    def run(self, kind, spec, timeout_s=None, **submit_args):
        """submit + wait + result."""
        job = self.wait(self.submit(kind, spec, **submit_args), timeout_s=timeout_s)
        return self.result(job)

    def table(self, result_or_job, pointer):
        """A table inside a result (JSON pointer) as a list of dicts."""
        is_result = isinstance(result_or_job, dict) and "links" not in result_or_job  # jobs have links
        result = result_or_job if is_result \
            else self.result(result_or_job)
        return to_rows(resolve_pointer(result, pointer))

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

    # -- sweeps (issue 10: POST /v1/sweeps) -------------------------------------------------
    def sweep(self, kind, base, axes, mode="grid", collect=None, name=None, tags=None):
        """POST /v1/sweeps {kind, base, axes, mode, collect}: one job per point of the axes,
        axes = [{"path": JSON pointer into the spec, "values": [...]} or {"path", "range"}],
        mode "grid" (product), "zip" or "sample"; collect = {column: JSON pointer into each
        result}. Returns the sweep resource (202, Location /v1/sweeps/{id})."""
        body = {"kind": kind, "base": base, "axes": axes, "mode": mode}
        if collect is not None:
            body["collect"] = collect
        if name is not None:
            body["name"] = name
        if tags is not None:
            body["tags"] = list(tags)
        return self._request("POST", "/v1/sweeps", body)[2]

    def get_sweep(self, sweep):
        return self._request("GET", "/v1/sweeps/" + self._id(sweep))[2]

    def wait_sweep(self, sweep, timeout_s=None):
        """Polls GET /v1/sweeps/{id} until it is no longer queued or running."""
        deadline = None if timeout_s is None else time.monotonic() + timeout_s
        while True:
            status, headers, body = self._request("GET", "/v1/sweeps/" + self._id(sweep))
            if body.get("state") not in ("queued", "running"):
                return body
            if deadline is not None and time.monotonic() > deadline:
                raise TimeoutError("sweep %s still %s" % (self._id(sweep), body.get("state")))
            time.sleep(_retry_after(headers))

    def sweep_table(self, sweep):
        """GET /v1/sweeps/{id}/table as a list of dicts (one per point: axes + collected)."""
        return to_rows(self._request("GET", "/v1/sweeps/" + self._id(sweep) + "/table")[2])


def _retry_after(headers):
    try:
        return min(max(float(headers.get("Retry-After", "0.5")), 0.05), 10.0)
    except (TypeError, ValueError):
        return 0.5

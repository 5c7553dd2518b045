// Checks the served contract with the tools users use, against a live server:
//   Spectral (spectral:oas) and Redocly (recommended) lint of GET /openapi.json: 0 errors;
//   ajv (2020-12, strict) compiles every component schema and validates a real result of every
//   kind (submitted from schemas/examples/<kind>.request.json, polled, read back) and every
//   example the document carries;
//   every sweep route exercised, each status documented and each body valid against the schema
//   its operation documents; description and x-unit coverage (coverage.mjs) at 100 %;
//   openapi-typescript generates types, client.ts compiles under tsc --strict, and the compiled
//   client submits, polls and reads a result.
// Prints the figures; exits non-zero if any check fails.
// Usage: node check.mjs [path/to/cablessail]   (npm ci first; run by scripts/test.sh)
import { spawn, spawnSync } from "node:child_process";
import { mkdtempSync, mkdirSync, readFileSync, readdirSync, rmSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { dirname, join, resolve } from "node:path";
import { fileURLToPath } from "node:url";
import Ajv2020 from "ajv/dist/2020.js";
import addFormats from "ajv-formats";
import { coverage } from "./coverage.mjs";

const here = dirname(fileURLToPath(import.meta.url));
const root = resolve(here, "../..");
const binary = process.argv[2] ?? process.env.CABLESSAIL_BINARY ?? join(root, "build/cablessail");
const out = join(here, "out");
const bin = (name) => join(here, "node_modules/.bin", name);
let failures = 0;
const fail = (what) => {
  failures += 1;
  console.log(`FAIL ${what}`);
};

function startServer() {
  const dir = mkdtempSync(join(tmpdir(), "cablessail-contract-"));
  const proc = spawn(binary, ["serve", "--db", join(dir, "jobs.db"), "--port", "0", "--workers", "2"],
                     { stdio: ["ignore", "pipe", "inherit"] });
  return new Promise((ok, no) => {
    let text = "";
    proc.stdout.on("data", (chunk) => {
      text += chunk;
      const m = text.match(/http:\/\/(\S+)/);
      if (m) ok({ url: `http://${m[1]}`, stop: () => { proc.kill("SIGTERM"); rmSync(dir, { recursive: true, force: true }); } });
    });
    proc.on("exit", (code) => no(new Error(`server exited ${code}`)));
  });
}

function run(cmd, args) {
  const r = spawnSync(cmd, args, { cwd: here, encoding: "utf8", maxBuffer: 64 << 20 });
  return { code: r.status, stdout: r.stdout ?? "", stderr: r.stderr ?? "" };
}

function spectral(doc) {
  const report = join(out, "spectral.json");
  run(bin("spectral"), ["lint", doc, "--ruleset", join(here, ".spectral.yaml"), "-f", "json", "-o", report, "-q"]);
  const findings = JSON.parse(readFileSync(report, "utf8"));
  const errors = findings.filter((f) => f.severity === 0), warnings = findings.filter((f) => f.severity === 1);
  for (const f of findings.filter((x) => x.severity <= 1))
    console.log(`  spectral ${f.severity === 0 ? "error" : "warning"} ${f.code} at ${f.path.join("/")}: ${f.message}`);
  console.log(`spectral (spectral:oas): ${errors.length} errors, ${warnings.length} warnings`);
  if (errors.length) fail("spectral errors");
}

function redocly(doc) {
  const r = run(bin("redocly"), ["lint", doc, "--config", join(here, "redocly.yaml"), "--format", "json"]);
  const start = r.stdout.indexOf("{");
  const report = JSON.parse(r.stdout.slice(start));
  for (const p of report.problems ?? [])
    console.log(`  redocly ${p.severity} ${p.ruleId} at ${p.location?.[0]?.pointer}: ${p.message}`);
  console.log(`redocly (recommended): ${report.totals.errors} errors, ${report.totals.warnings} warnings`);
  if (report.totals.errors) fail("redocly errors");
}

// The document's component schemas as one 2020-12 resource, so each compiles with its refs.
function makeAjv(doc) {
  // allowUnionTypes: OpenAPI 3.1 writes a nullable value as type: [T, "null"], which strictTypes
  // otherwise refuses; every other strict check stays on.
  const ajv = new Ajv2020({ strict: true, allowUnionTypes: true, allErrors: true, discriminator: true });
  addFormats(ajv);
  ajv.addKeyword({ keyword: "x-unit", schemaType: "string" });
  const text = JSON.stringify(doc.components.schemas).replaceAll('"#/components/schemas/', '"urn:cablessail:openapi#/$defs/');
  ajv.addSchema({ $id: "urn:cablessail:openapi", $defs: JSON.parse(text) });
  return ajv;
}

function compileAll(ajv, doc) {
  const validators = {};
  let errors = 0;
  for (const name of Object.keys(doc.components.schemas)) {
    try {
      validators[name] = ajv.compile({ $ref: `urn:cablessail:openapi#/$defs/${name}` });
    } catch (e) {
      errors += 1;
      console.log(`  ajv cannot compile ${name}: ${e.message}`);
    }
  }
  console.log(`ajv strict: ${Object.keys(validators).length} of ${Object.keys(doc.components.schemas).length} component schemas compile`);
  if (errors) fail("ajv compile");
  return validators;
}

function check(validators, schema, value, what) {
  const validate = validators[schema];
  if (!validate) return fail(`${what}: no schema ${schema}`);
  if (!validate(value)) {
    fail(`${what} against ${schema}`);
    console.log(JSON.stringify(validate.errors.slice(0, 5), null, 1));
    return false;
  }
  return true;
}

async function getJson(url, init) {
  const r = await fetch(url, init);
  return { status: r.status, body: await r.json() };
}

// A real result of every kind from the live server, validated against the kind's result schema.
async function realResults(url, validators) {
  const dir = join(root, "schemas/examples");
  const kinds = readdirSync(dir).filter((f) => f.endsWith(".request.json")).map((f) => f.split(".")[0]);
  let ok = 0;
  for (const kind of kinds) {
    const request = JSON.parse(readFileSync(join(dir, `${kind}.request.json`), "utf8"));
    check(validators, "JobRequest", request, `request example ${kind}`);
    const posted = await getJson(`${url}/v1/jobs`, { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(request) });
    let job = posted.body;
    if (posted.status !== 202) { fail(`${kind}: POST answered ${posted.status}`); continue; }
    check(validators, "Job", job, `${kind} job`);
    while (job.state === "queued" || job.state === "running") {
      await new Promise((r) => setTimeout(r, 100));
      job = (await getJson(`${url}/v1/jobs/${job.id}`)).body;
    }
    if (job.state !== "succeeded") { fail(`${kind}: ${job.state} ${JSON.stringify(job.error)}`); continue; }
    const result = await getJson(`${url}/v1/jobs/${job.id}/result`);
    if (check(validators, `${kind}_result`, result.body, `${kind} real result`)) ok += 1;
    const example = JSON.parse(readFileSync(join(dir, `${kind}.result.json`), "utf8"));
    check(validators, `${kind}_result`, example, `${kind} example result`);
  }
  console.log(`ajv strict: ${ok} of ${kinds.length} kinds' real results valid`);
}

// A real exchange with the live server, checked against the document itself: the status must be
// one the operation lists and the body must validate against that response's schema.
function exchangeChecker(doc, ajv) {
  const compiled = new Map();
  const validatorFor = (schema) => {
    const key = JSON.stringify(schema);
    if (!compiled.has(key))
      compiled.set(key, ajv.compile(JSON.parse(key.replaceAll('"#/components/schemas/', '"urn:cablessail:openapi#/$defs/'))));
    return compiled.get(key);
  };
  let exchanges = 0;
  const exchange = async (method, template, path, init = {}) => {
    const op = doc.paths[template]?.[method.toLowerCase()];
    const what = `${method} ${path}`;
    if (!op) { fail(`${what}: ${method} ${template} is not in the document`); return {}; }
    const r = await fetch(path.startsWith("http") ? path : `${exchange.url}${path}`, { method, ...init });
    const text = await r.text();
    exchanges += 1;
    const response = op.responses[String(r.status)];
    if (!response) { fail(`${what}: status ${r.status} is not documented (${Object.keys(op.responses)})`); return { status: r.status }; }
    const type = (r.headers.get("content-type") ?? "").split(";")[0].trim();
    const media = response.content?.[type];
    if (text.length > 0 && !media) fail(`${what}: ${r.status} ${type} is not a documented media type`);
    let body = text;
    if (media && type.endsWith("json")) {
      body = JSON.parse(text);
      const validate = validatorFor(media.schema);
      if (!validate(body)) {
        fail(`${what} ${r.status} against its documented schema`);
        console.log(JSON.stringify(validate.errors.slice(0, 5), null, 1));
      }
    }
    return { status: r.status, body, headers: r.headers };
  };
  exchange.count = () => exchanges;
  return exchange;
}

// Every example the document carries (captured exchanges, request bodies) against the schema of
// the media type it is attached to.
function documentExamples(doc, ajv) {
  let checked = 0;
  for (const [path, item] of Object.entries(doc.paths))
    for (const [method, op] of Object.entries(item)) {
      const media = [];
      for (const [code, r] of Object.entries(op.responses ?? {}))
        for (const [type, m] of Object.entries(r.content ?? {})) media.push([`${code} ${type}`, type, m]);
      for (const [type, m] of Object.entries(op.requestBody?.content ?? {})) media.push([`request ${type}`, type, m]);
      for (const [where, type, m] of media)
        for (const [name, example] of Object.entries(m.examples ?? {})) {
          if (!type.endsWith("json")) {
            if (typeof example.value !== "string") fail(`${method} ${path} ${where} example ${name}: not text`);
            continue;
          }
          const text = JSON.stringify(m.schema).replaceAll('"#/components/schemas/', '"urn:cablessail:openapi#/$defs/');
          const validate = ajv.compile(JSON.parse(text));
          checked += 1;
          if (!validate(example.value)) {
            fail(`${method} ${path} ${where} example ${name}`);
            console.log(JSON.stringify(validate.errors.slice(0, 5), null, 1));
          }
        }
    }
  console.log(`ajv strict: ${checked} examples in the document validated against their schemas`);
}

// The sweep routes end to end on the live server; every response validated as documented.
async function sweepExchanges(url, doc, ajv) {
  const exchange = exchangeChecker(doc, ajv);
  exchange.url = url;
  const json = (body) => ({ headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) });
  const request = JSON.parse(readFileSync(join(root, "schemas/examples/requests/submitSweep.json"), "utf8"));
  const posted = await exchange("POST", "/v1/sweeps", "/v1/sweeps", json(request));
  if (posted.status !== 202) return fail(`POST /v1/sweeps answered ${posted.status}`);
  const id = posted.body.id, base = `/v1/sweeps/${id}`;
  let sweep = posted.body;
  for (let i = 0; i < 600 && (sweep.state === "queued" || sweep.state === "running"); ++i) {
    await new Promise((r) => setTimeout(r, 100));
    sweep = (await exchange("GET", "/v1/sweeps/{id}", base)).body;
  }
  if (sweep.state !== "succeeded") fail(`sweep ${id} ended ${sweep.state}`);
  await exchange("GET", "/v1/sweeps/{id}", base, { headers: { "If-None-Match": "\"x\"" } });
  await exchange("GET", "/v1/sweeps/{id}/table", base + "/table");
  await exchange("GET", "/v1/sweeps/{id}/table", base + "/table", { headers: { Accept: "text/csv" } });
  await exchange("GET", "/v1/sweeps/{id}/table.csv", base + "/table.csv");
  await exchange("GET", "/v1/sweeps", "/v1/sweeps?kind=mission_check&limit=5");
  await exchange("GET", "/v1/sweeps", "/v1/sweeps?state=succeeded");
  await exchange("GET", "/v1/jobs", `/v1/jobs?sweep=${id}&view=summary`);
  await exchange("POST", "/v1/sweeps/{id}/extend", base + "/extend", json({ axes: [{ path: request.axes[0].path, values: [4] }] }));
  const bodiless = { headers: { "X-Requested-With": "check" } };
  for (const action of ["cancel", "retry"]) {
    const r = await exchange("POST", `/v1/sweeps/{id}/${action}`, `${base}/${action}`, bodiless);
    if (r.status !== 202) fail(`POST ${base}/${action}: answered ${r.status}, expected 202`);
  }
  // The problems, as the server answers them.
  const problems = [
    ["GET", "/v1/sweeps/{id}", "/v1/sweeps/s0nosuchsweep", {}, 404],
    ["GET", "/v1/sweeps/{id}/table", "/v1/sweeps/s0nosuchsweep/table", {}, 404],
    ["POST", "/v1/sweeps/{id}/cancel", "/v1/sweeps/s0nosuchsweep/cancel", bodiless, 404],
    ["POST", "/v1/sweeps/{id}/cancel", base + "/cancel", {}, 403],  // the cross-site guard
    ["GET", "/v1/sweeps", "/v1/sweeps?limit=0", {}, 422],
    ["POST", "/v1/sweeps", "/v1/sweeps", { headers: { "Content-Type": "application/json" }, body: "{" }, 400],
    ["POST", "/v1/sweeps", "/v1/sweeps", { headers: { "Content-Type": "text/plain" }, body: "{}" }, 415],
    ["POST", "/v1/sweeps", "/v1/sweeps", json({ ...request, axes: [{ path: "/no_such_field", values: [1] }] }), 422],
    ["POST", "/v1/sweeps", "/v1/sweeps", json({ ...request, axes: [{ path: request.axes[0].path, values: [-1] }] }), 422],
    ["POST", "/v1/sweeps", "/v1/sweeps", { headers: { "Content-Type": "application/json" }, body: JSON.stringify({ ...request, name: "x".repeat(2 << 20) }) }, 413],
    ["POST", "/v1/sweeps/{id}/extend", base + "/extend", json({ samples: 0 }), 422],
    // issue 26: the presets against their own schema, and a where= pointer no kind has
    ["GET", "/v1/presets", "/v1/presets", {}, 200],
    ["GET", "/v1/jobs", "/v1/jobs?where=%2Fspec%2Fno_such_field%3D1", {}, 422],
  ];
  for (const [method, template, path, init, want] of problems) {
    const r = await exchange(method, template, path, init);
    if (r.status !== want) fail(`${method} ${path}: answered ${r.status}, expected ${want}`);
  }
  // A header the server sends must be one the response declares.
  const page = await exchange("GET", "/v1/sweeps", "/v1/sweeps?limit=1");
  const declared = doc.paths["/v1/sweeps"].get.responses["200"].headers ?? {};
  if (page.headers?.get("link") && !declared.Link) fail("GET /v1/sweeps sends Link but does not declare it");
  for (const [template, op, code, name] of [["/v1/jobs/{id}", "get", "200", "ETag"], ["/v1/jobs", "post", "202", "Location"],
                                            ["/v1/jobs/{id}/result", "get", "206", "Content-Range"]])
    if (!doc.paths[template][op].responses[code].headers?.[name]) fail(`${op} ${template} ${code} does not declare ${name}`);
  console.log(`sweeps: ${exchange.count()} live exchanges, every status documented and every body valid against its schema`);
}

function typedClient(doc) {
  // --default-non-nullable=false: a property with a default may be left out of a request.
  const gen = run(bin("openapi-typescript"), [join(out, "openapi.json"), "-o", join(out, "schema.d.ts"),
                                              "--default-non-nullable=false"]);
  if (gen.code !== 0) { fail("openapi-typescript"); console.log(gen.stderr); return false; }
  const tsc = run(bin("tsc"), ["-p", join(here, "tsconfig.json")]);
  const errors = (tsc.stdout.match(/error TS\d+/g) ?? []).length;
  if (errors) console.log(tsc.stdout.split("\n").slice(0, 20).join("\n"));
  console.log(`typed client (openapi-typescript + tsc --strict): ${errors} compile errors`);
  if (tsc.code !== 0) { fail("tsc"); return false; }
  return true;
}

mkdirSync(out, { recursive: true });
const server = await startServer();
try {
  const doc = (await getJson(`${server.url}/openapi.json`)).body;
  const docPath = join(out, "openapi.json");
  writeFileSync(docPath, JSON.stringify(doc, null, 1));
  spectral(docPath);
  redocly(docPath);
  // The linters ran synchronously; let the event loop see the server close idle keep-alive
  // connections before the next request, or fetch would reuse a closed socket.
  await new Promise((r) => setTimeout(r, 100));
  const validators = compileAll(makeAjv(doc), doc);
  await realResults(server.url, validators);
  documentExamples(doc, makeAjv(doc));
  // documentExamples compiles synchronously too (seconds on a busy machine): the same yield.
  await new Promise((r) => setTimeout(r, 100));
  await sweepExchanges(server.url, doc, makeAjv(doc));
  // Every property, parameter and response described, every physical number with an x-unit.
  if (!coverage(doc)) fail("description or x-unit coverage below 100 %");
  if (typedClient(doc)) {
    const r = run("node", [join(out, "js/client.js"), server.url]);
    console.log(r.stdout.trim());
    if (r.code !== 0) { fail("typed client run"); console.log(r.stderr); }
  }
} finally {
  server.stop();
}
console.log(failures ? `contract: ${failures} checks failed` : "contract: all checks passed");
process.exit(failures ? 1 : 0);

// Checks the served contract with the tools users use, against a live server:
//   Spectral (spectral:oas) and Redocly (recommended) lint of GET /openapi.json: 0 errors;
//   ajv (2020-12, strict) compiles every component schema and validates a real result of every
//   kind (submitted from schemas/examples/<kind>.request.json, polled, read back) and every
//   example the document carries;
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

// Share of spec and result properties with a description and an x-unit.
function described(doc) {
  const schemas = doc.components.schemas;
  let total = 0, withDescription = 0, withUnit = 0;
  const missing = [];
  const walk = (node, path, seen) => {
    if (!node || typeof node !== "object") return;
    if (node.$ref) {
      const name = node.$ref.split("/").pop();
      if (!seen.has(name)) walk(schemas[name], path, new Set([...seen, name]));
      return;
    }
    for (const [key, prop] of Object.entries(node.properties ?? {})) {
      total += 1;
      const target = prop.$ref ? schemas[prop.$ref.split("/").pop()] : prop;
      if (prop.description || target?.description) withDescription += 1; else missing.push(`${path}/${key}`);
      if (prop["x-unit"] !== undefined || target?.["x-unit"] !== undefined) withUnit += 1;
      walk(prop, `${path}/${key}`, seen);
    }
    for (const k of ["items", "additionalProperties"]) if (typeof node[k] === "object") walk(node[k], `${path}/${k}`, seen);
    for (const k of ["oneOf", "anyOf", "allOf"]) for (const s of node[k] ?? []) walk(s, path, seen);
  };
  for (const name of Object.keys(schemas).filter((n) => /_(spec|result)$/.test(n))) walk(schemas[name], name, new Set([name]));
  const pct = (n) => ((100 * n) / Math.max(total, 1)).toFixed(1);
  console.log(`described spec+result properties: ${withDescription} of ${total} (${pct(withDescription)} %), with x-unit: ${withUnit} (${pct(withUnit)} %)`);
  writeFileSync(join(out, "undescribed.txt"), missing.join("\n") + "\n");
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
  described(doc);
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

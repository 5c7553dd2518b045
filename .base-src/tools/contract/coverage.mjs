// Description and unit coverage of the contract: every property of every schema (the OpenAPI
// document's components and the kind schemas in schemas/), every parameter and every response
// must have a description, and every numeric property an `x-unit` (SI; "1" for dimensionless,
// "count" for counts are not required: integers that are counts need none). Node.js only, no
// packages, so it runs before `npm ci`:
//   node tools/contract/coverage.mjs [openapi.json] [--list]
// With no document it fetches nothing: it checks schemas/ alone. check.mjs calls coverage() on
// the served document. Exits 1 when anything is missing.
import { readFileSync, readdirSync } from "node:fs";
import { dirname, join, resolve } from "node:path";
import { fileURLToPath, pathToFileURL } from "node:url";

const here = dirname(fileURLToPath(import.meta.url));
const root = resolve(here, "../..");

// A unit suffix in a field name means a physical quantity, whatever its JSON type.
const kUnitSuffix = /_(m|m2|m3|m4|mm|n|nm|pa|kg|kg_m2|kg_m3|s|rad|deg|rad_s|hz|a|v|w|j|ohm|h|wb|n_m|n_per_m|m_s|rev|pct)$/;

function isNumeric(schema, lookup, depth = 0) {
  if (!schema || typeof schema !== "object" || depth > 8) return false;
  if (schema.$ref) return isNumeric(lookup(schema.$ref), lookup, depth + 1);
  const types = [].concat(schema.type ?? []);
  if (types.includes("number")) return true;
  if (types.includes("array")) {
    if (isNumeric(schema.items, lookup, depth + 1)) return true;
    if ((schema.prefixItems ?? []).some((s) => isNumeric(s, lookup, depth + 1))) return true;
  }
  for (const k of ["oneOf", "anyOf", "allOf"])
    if ((schema[k] ?? []).some((s) => isNumeric(s, lookup, depth + 1))) return true;
  return false;
}

// Walks every schema node of `root` (not following $ref: each definition is counted once where
// it is written) and reports each property.
function walkProperties(node, path, visit) {
  if (!node || typeof node !== "object") return;
  if (Array.isArray(node)) {
    node.forEach((n, i) => walkProperties(n, `${path}/${i}`, visit));
    return;
  }
  for (const [key, prop] of Object.entries(node.properties ?? {})) {
    visit(`${path}/properties/${key}`, key, prop);
    walkProperties(prop, `${path}/properties/${key}`, visit);
  }
  for (const k of ["items", "additionalProperties", "not", "if", "then", "else"])
    if (node[k] && typeof node[k] === "object") walkProperties(node[k], `${path}/${k}`, visit);
  for (const k of ["oneOf", "anyOf", "allOf", "prefixItems"])
    if (Array.isArray(node[k])) walkProperties(node[k], `${path}/${k}`, visit);
  for (const k of ["$defs", "patternProperties"])
    for (const [name, sub] of Object.entries(node[k] ?? {})) walkProperties(sub, `${path}/${k}/${name}`, visit);
}

class Tally {
  constructor(name) {
    this.name = name;
    this.total = 0;
    this.described = 0;
    this.numeric = 0;
    this.withUnit = 0;
    this.missing = [];
  }
  property(where, key, prop, lookup) {
    this.total += 1;
    const target = prop.$ref ? lookup(prop.$ref) : null;
    if (prop.description || target?.description) this.described += 1;
    else this.missing.push(`no description: ${where}`);
    // Integers are counts, indices and ids unless the name carries a unit suffix.
    if (isNumeric(prop, lookup) || kUnitSuffix.test(key)) {
      this.numeric += 1;
      if (prop["x-unit"] !== undefined || target?.["x-unit"] !== undefined) this.withUnit += 1;
      else this.missing.push(`no x-unit: ${where}`);
    }
  }
  line() {
    const pct = (n, d) => ((100 * n) / Math.max(d, 1)).toFixed(1);
    return `${this.name}: ${this.described} of ${this.total} described (${pct(this.described, this.total)} %), ` +
           `${this.withUnit} of ${this.numeric} numeric with x-unit (${pct(this.withUnit, this.numeric)} %)`;
  }
  get ok() { return this.described === this.total && this.withUnit === this.numeric; }
}

// The kind schemas as compiled into the server (schemas/*.json, $refs into their own $defs or
// common.json's).
export function schemaFilesCoverage() {
  const dir = join(root, "schemas");
  const files = Object.fromEntries(readdirSync(dir).filter((f) => f.endsWith(".json"))
    .map((f) => [f, JSON.parse(readFileSync(join(dir, f), "utf8"))]));
  const tally = new Tally("schemas/*.json properties");
  for (const [file, doc] of Object.entries(files)) {
    const lookup = (ref) => {
      const [target, pointer] = ref.split("#");
      const base = target ? files[target.replace(/^urn:cablessail:schema:/, "") + ".json"] ?? files[target] : doc;
      let node = base;
      for (const seg of (pointer ?? "").split("/").slice(1)) node = node?.[seg];
      return node ?? files["common.json"].$defs[ref.split("/").pop()];
    };
    walkProperties(doc, file, (where, key, prop) => tally.property(where, key, prop, lookup));
  }
  return tally;
}

export function documentCoverage(doc) {
  const schemas = doc.components?.schemas ?? {};
  const lookup = (ref) => schemas[ref.split("/").pop()];
  const props = new Tally("OpenAPI component properties");
  for (const [name, schema] of Object.entries(schemas))
    walkProperties(schema, `#/components/schemas/${name}`, (where, key, prop) => props.property(where, key, prop, lookup));
  const params = new Tally("OpenAPI parameters");
  const responses = new Tally("OpenAPI responses");
  for (const [path, item] of Object.entries(doc.paths ?? {})) {
    for (const [method, op] of Object.entries(item)) {
      for (const p of [...(item.parameters ?? []), ...(op.parameters ?? [])]) {
        params.property(`${method.toUpperCase()} ${path} ${p.in} ${p.name}`, p.name, { ...p.schema, description: p.description, "x-unit": p["x-unit"] ?? p.schema?.["x-unit"] }, lookup);
        // Properties of a parameter's inline object schema are covered as properties above.
      }
      for (const [code, r] of Object.entries(op.responses ?? {})) {
        responses.total += 1;
        if (r.description && r.description.trim().length > 0) responses.described += 1;
        else responses.missing.push(`no description: ${method.toUpperCase()} ${path} ${code}`);
      }
    }
  }
  return [props, params, responses];
}

export function coverage(doc, { list = false } = {}) {
  const tallies = [...(doc ? documentCoverage(doc) : []), schemaFilesCoverage()];
  for (const t of tallies) {
    console.log(`coverage ${t.line()}`);
    if (list || !t.ok) for (const m of t.missing.slice(0, list ? Infinity : 40)) console.log(`  ${m}`);
    if (!list && t.missing.length > 40) console.log(`  ... and ${t.missing.length - 40} more (--list)`);
  }
  return tallies.every((t) => t.ok);
}

if (import.meta.url === pathToFileURL(process.argv[1]).href) {
  const args = process.argv.slice(2);
  const file = args.find((a) => !a.startsWith("--"));
  const doc = file ? JSON.parse(readFileSync(file, "utf8")) : null;
  process.exit(coverage(doc, { list: args.includes("--list") }) ? 0 : 1);
}

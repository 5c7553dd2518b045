// A typed client over the types openapi-typescript generates from GET /openapi.json. It must
// compile under tsc --strict (check.mjs counts the errors) and then runs submit → poll → result
// against the server given as argv[2].
import type { components } from "./out/schema.js";

declare const process: { argv: string[]; exit(code: number): never };

type Job = components["schemas"]["Job"];
type JobRequest = components["schemas"]["JobRequest"];
type BoomRequest = components["schemas"]["boom_statics"];
type BoomResult = components["schemas"]["boom_statics_result"];
type Problem = components["schemas"]["Problem"];

class ApiError extends Error {
  constructor(readonly status: number, readonly problem: Problem) {
    super(`${status} ${problem.detail}`);
  }
}

async function call<T>(base: string, path: string, init?: RequestInit): Promise<T> {
  const r = await fetch(base + path, init);
  const body: unknown = await r.json();
  if (!r.ok) throw new ApiError(r.status, body as Problem);
  return body as T;
}

export async function submit(base: string, request: JobRequest): Promise<Job> {
  return call<Job>(base, "/v1/jobs", {
    method: "POST",
    headers: { "Content-Type": "application/json" },
    body: JSON.stringify(request),
  });
}

export async function waitFor(base: string, job: Job): Promise<Job> {
  let current = job;
  while (current.state === "queued" || current.state === "running") {
    await new Promise((r) => setTimeout(r, 50));
    current = await call<Job>(base, `/v1/jobs/${current.id}`);
  }
  return current;
}

async function main(base: string): Promise<void> {
  const request: BoomRequest = {
    kind: "boom_statics",
    name: "typed client",
    spec: {
      boom: { preset: "solar_cruiser" },
      model: "ccsub",
      tendons: [{ routing: "direct", angle_deg: 0, tension_n: 84.5198 }],
    },
  };
  const done = await waitFor(base, await submit(base, request));
  if (done.state !== "succeeded") throw new Error(`job ${done.id} ${done.state}`);
  const result = await call<BoomResult>(base, `/v1/jobs/${done.id}/result`);
  if (result.spec_hash !== done.spec_hash) throw new Error("result of another spec");
  console.log(`typed client run: ${done.id} ${done.state}, summary: ${result.summary}`);
  try {
    await call<Job>(base, "/v1/jobs/nope");
    throw new Error("expected a 404");
  } catch (e) {
    if (!(e instanceof ApiError) || e.status !== 404) throw e;
  }
}

main(process.argv[2] ?? "http://127.0.0.1:8080").catch((e: unknown) => {
  console.error(e);
  process.exit(1);
});

// The public API, with the tab's token (sessionStorage only; never in a URL) as a bearer token.
const TOKEN_KEY = 'cablessail.token';

export function token(): string | null {
  return sessionStorage.getItem(TOKEN_KEY);
}
export function setToken(t: string | null): void {
  if (t) sessionStorage.setItem(TOKEN_KEY, t);
  else sessionStorage.removeItem(TOKEN_KEY);
}

import type { Problem } from './types';

export class ApiError extends Error {
  // problem: the response's RFC 9457 body, or null when it had none (or was not JSON).
  constructor(
    public status: number,
    public problem: Partial<Problem> | null,
  ) {
    super(problem?.detail ?? problem?.title ?? `HTTP ${status}`);
  }
}

function headers(extra: Record<string, string> = {}): Record<string, string> {
  // X-Requested-With: the server's forgery guard lets a bodiless POST (cancel) through with it.
  const h: Record<string, string> = {
    Accept: 'application/json',
    'X-Requested-With': 'cablessail-dashboard',
    ...extra,
  };
  const t = token();
  if (t) h.Authorization = `Bearer ${t}`;
  return h;
}

// T: the response schema of the route (types.ts); the server answers with that schema.
export async function api<T = unknown>(
  path: string,
  init: { method?: string; body?: unknown; headers?: Record<string, string> } = {},
): Promise<T> {
  const body = init.body === undefined ? undefined : JSON.stringify(init.body);
  const res = await fetch(path, {
    method: init.method ?? (body ? 'POST' : 'GET'),
    headers: headers({ ...(body ? { 'Content-Type': 'application/json' } : {}), ...init.headers }),
    body,
  });
  const text = await res.text();
  const parsed = text ? JSON.parse(text) : null;
  if (!res.ok) throw new ApiError(res.status, parsed as Partial<Problem> | null);
  return parsed as T;
}

export async function apiText(path: string, accept: string): Promise<string> {
  const res = await fetch(path, { headers: headers({ Accept: accept }) });
  if (!res.ok) throw new ApiError(res.status, await res.json().catch(() => null));
  return res.text();
}

export interface Who {
  user: string;
  project: string | null;
  role: 'reader' | 'writer' | 'admin';
}
let whoCache: Promise<Who> | null = null;
export function whoami(refresh = false): Promise<Who> {
  if (refresh || !whoCache) whoCache = api<Who>('/v1/whoami');
  return whoCache;
}
export function canWrite(w: Who | null): boolean {
  return !!w && (w.role === 'writer' || w.role === 'admin');
}

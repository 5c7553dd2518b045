// The dashboard: hash routing (every view's state is in the URL, so links are shareable), a
// token box (kept in sessionStorage for this tab), and the pages.
import './style.css';
import { h, errorBox } from './dom';
import { token, setToken, whoami, Who, canWrite } from './api';
import { parseRoute } from './shape';
import { runsPage } from './pages/runs';
import { runPage } from './pages/run';
import { sweepPage, sweepsPage } from './pages/sweep';
import { comparePage } from './pages/compare';
import { submitPage } from './pages/submit';

export interface Ctx {
  who: Who | null;
  params: URLSearchParams;
  id: string | null;
  // Stops the page's polling when the route changes.
  onLeave: (f: () => void) => void;
}

const app = document.getElementById('app')!;
const nav = document.getElementById('nav')!;
const whoEl = document.getElementById('who')!;
let leave: (() => void)[] = [];
let generation = 0; // only the latest route renders (an earlier one may still be fetching)

function renderNav(who: Who | null) {
  const links: [string, string][] = [
    ['#/runs', 'Runs'],
    ['#/sweeps', 'Sweeps'],
    ['#/compare', 'Compare'],
  ];
  if (canWrite(who)) links.push(['#/submit', 'Submit']);
  const page = parseRoute(location.hash).page;
  nav.replaceChildren(
    ...links.map(([href, text]) => h('a', { href, 'aria-current': href.slice(2) === page ? 'page' : undefined }, text)),
  );
}

function tokenForm() {
  const input = h('input', {
    id: 'token',
    type: 'password',
    autocomplete: 'off',
    placeholder: token() ? 'token set for this tab' : 'bearer token (if the server needs one)',
  });
  const form = h(
    'form',
    {
      class: 'token',
      onsubmit: (e: Event) => {
        e.preventDefault();
        setToken(input.value.trim() || null);
        input.value = '';
        void route(true);
      },
    },
    h('label', { for: 'token' }, 'Token'),
    input,
    h('button', { type: 'submit' }, 'Use'),
    h(
      'button',
      {
        type: 'button',
        onclick: () => {
          setToken(null);
          void route(true);
        },
      },
      'Sign out',
    ),
  );
  document.getElementById('auth')!.replaceChildren(form);
}

async function route(refreshWho = false) {
  leave.forEach((f) => f());
  const myLeave: (() => void)[] = [];
  leave = myLeave;
  const mine = ++generation;
  const r = parseRoute(location.hash);
  const started = performance.now();
  delete document.body.dataset.routeMs;
  let who: Who | null = null;
  try {
    who = await whoami(refreshWho);
    if (mine !== generation) return;
    whoEl.textContent = `${who.user} · ${who.project ?? 'all projects'} · ${who.role}`;
  } catch (e) {
    if (mine !== generation) return;
    whoEl.textContent = 'not signed in';
  }
  renderNav(who);
  const ctx: Ctx = { who, params: r.params, id: r.id, onLeave: (f) => myLeave.push(f) };
  app.replaceChildren(h('p', { class: 'muted' }, 'Loading…'));
  try {
    const pages: Record<string, (c: Ctx) => Promise<HTMLElement>> = {
      runs: runsPage,
      run: runPage,
      sweeps: sweepsPage,
      sweep: sweepPage,
      compare: comparePage,
      submit: submitPage,
    };
    const page = pages[r.page] ?? runsPage;
    const el = await page(ctx);
    if (mine !== generation) return myLeave.forEach((f) => f()); // superseded: stop its polling
    app.replaceChildren(el);
    // Route change to drawn (fetches, shaping, plots), for the timing script (web/bench).
    requestAnimationFrame(() => {
      document.body.dataset.routeMs = (performance.now() - started).toFixed(1);
    });
    const heading = app.querySelector('h1');
    if (heading) document.title = `${heading.textContent} · cablessail`;
  } catch (e) {
    if (mine === generation) app.replaceChildren(errorBox(e));
  }
}

tokenForm();
window.addEventListener('hashchange', () => void route());
void route();

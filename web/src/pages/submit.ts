// Submit: a form built from the kind's spec JSON Schema (GET /v1/kinds/{kind}): defaults filled,
// units shown, the server's 422 errors shown at their field. "Run again" prefills from a run's
// request (GET /v1/jobs/{id}/request).
import { h, errorBox } from '../dom';
import { api, ApiError, canWrite } from '../api';
import { buildRoute, errorsByField, Field, Preset, presetText, schemaFields, specFromForm } from '../shape';
import type { Ctx } from '../main';
import type { JobRequest, Kind, Presets, Job } from '../types';

const KINDS = ['mission_check', 'boom_statics'];
// First values for required object fields that have no schema default.
const STARTERS: Record<string, Record<string, unknown>> = {
  boom_statics: { boom: { preset: 'solar_cruiser' }, tendons: [{ routing: 'direct', angle_deg: 0, tension_n: 50 }] },
};

function initial(f: Field, value: unknown): string {
  if (value === undefined) return '';
  if (f.kind === 'json' || (typeof value === 'object' && value !== null)) return JSON.stringify(value);
  return String(value);
}

function input(f: Field, value: string, describedBy: string): HTMLElement {
  const id = `s-${f.name}`;
  const common = {
    id,
    name: f.name,
    'aria-describedby': describedBy,
    'aria-required': f.required ? 'true' : undefined,
  };
  if (f.kind === 'enum')
    return h(
      'select',
      common,
      h('option', { value: '' }, 'default'),
      ...(f.options ?? []).map((o) => h('option', { value: o, selected: o === value }, o)),
    );
  if (f.kind === 'boolean')
    return h(
      'select',
      common,
      h('option', { value: '' }, 'default'),
      ...['true', 'false'].map((o) => h('option', { value: o, selected: o === value }, o)),
    );
  if (f.kind === 'json') return h('textarea', { ...common, rows: 2, spellcheck: false }, value);
  return h('input', {
    ...common,
    value,
    inputmode: f.kind === 'number' || f.kind === 'integer' ? 'decimal' : undefined,
  });
}

// A field named after a preset category (spacecraft, boom, requirements, ...) offers its presets:
// choosing one fills the field, which stays editable (e.g. overrides beside "preset").
function presetPicker(
  f: Field,
  choices: Preset[] | undefined,
  control: HTMLInputElement | HTMLTextAreaElement | HTMLSelectElement,
): HTMLElement | null {
  if (!Array.isArray(choices) || !choices.length || f.kind === 'number' || f.kind === 'integer' || f.kind === 'boolean')
    return null;
  return h(
    'select',
    {
      id: `p-${f.name}`,
      class: 'preset',
      'aria-label': `${f.name}: start from a preset`,
      onchange: (e: Event) => {
        const chosen = choices.find((c) => c.name === (e.target as HTMLSelectElement).value);
        if (chosen) control.value = presetText(f, chosen);
      },
    },
    h('option', { value: '' }, 'Start from a preset…'),
    ...choices.map((c) =>
      h(
        'option',
        { value: c.name, title: c.description ?? '' },
        c.description ? `${c.name} — ${c.description}` : c.name,
      ),
    ),
  );
}

export async function submitPage(ctx: Ctx): Promise<HTMLElement> {
  const out = h('section', {}, h('h1', {}, 'Submit a run'));
  if (!canWrite(ctx.who)) {
    out.append(h('p', {}, 'Submitting needs a writer token; this one can only read.'));
    return out;
  }
  const from = ctx.params.get('from');
  const request = from ? await api<JobRequest>(`/v1/jobs/${from}/request`) : null;
  const kind = request?.kind ?? (KINDS.includes(ctx.params.get('kind') ?? '') ? ctx.params.get('kind')! : KINDS[0]);
  const [desc, presetList] = await Promise.all([api<Kind>(`/v1/kinds/${kind}`), api<Presets>('/v1/presets')]);
  const presets: Record<string, Preset[]> = presetList?.categories ?? {};
  const fields = schemaFields(desc.spec_schema, desc.spec_order);
  const start: Record<string, unknown> = request?.spec ?? STARTERS[kind] ?? {};
  const kindSel = h(
    'select',
    {
      id: 's-kind',
      onchange: (e: Event) => {
        location.hash = buildRoute('submit', null, { kind: (e.target as HTMLSelectElement).value });
      },
    },
    ...(KINDS.includes(kind) ? KINDS : [kind, ...KINDS]).map((k) => h('option', { value: k, selected: k === kind }, k)),
  );
  const name = h('input', { id: 's-name', value: request?.name ?? '' });
  const tags = h('input', { id: 's-tags', value: (request?.tags ?? []).join(', ') });
  const messages: Record<string, HTMLElement> = {};
  const controls: Record<string, HTMLInputElement | HTMLSelectElement | HTMLTextAreaElement> = {};
  const form = h('form', { class: 'submit', novalidate: true });
  form.append(
    h('p', {}, desc.summary ?? ''),
    h('div', { class: 'field' }, h('label', { for: 's-kind' }, 'Kind'), kindSel),
    h('div', { class: 'field' }, h('label', { for: 's-name' }, 'Name'), name),
    h('div', { class: 'field' }, h('label', { for: 's-tags' }, 'Tags (comma separated)'), tags),
  );
  for (const f of fields) {
    const msgId = `m-${f.name}`,
      helpId = `d-${f.name}`;
    const value = initial(f, start[f.name] ?? f.def);
    const el = input(f, value, `${msgId} ${helpId}`) as HTMLInputElement | HTMLSelectElement | HTMLTextAreaElement;
    controls[f.name] = el;
    messages[f.name] = h('span', { id: msgId, class: 'field-error', 'aria-live': 'polite' });
    const bounds = [
      f.min !== undefined ? `${f.exclusiveMin ? '>' : '≥'} ${f.min}` : '',
      f.max !== undefined ? `${f.exclusiveMax ? '<' : '≤'} ${f.max}` : '',
    ]
      .filter(Boolean)
      .join(', ');
    form.append(
      h(
        'div',
        { class: 'field', 'data-field': f.name },
        h('label', { for: `s-${f.name}` }, f.name, f.required ? ' *' : ''),
        h('span', { class: 'with-unit' }, el, f.unit ? h('span', { class: 'unit' }, f.unit) : null),
        presetPicker(f, presets[f.name], el),
        h('small', { id: helpId }, [f.description, bounds].filter(Boolean).join(' · ')),
        messages[f.name],
      ),
    );
  }
  const general = h('div', { 'aria-live': 'polite' });
  form.append(general, h('button', { type: 'submit' }, 'Submit'));
  form.addEventListener('submit', async (e) => {
    e.preventDefault();
    Object.values(messages).forEach((m) => (m.textContent = ''));
    Object.values(controls).forEach((c) => c.removeAttribute('aria-invalid'));
    general.replaceChildren();
    const raw = Object.fromEntries(Object.entries(controls).map(([k, c]) => [k, c.value]));
    const { spec, errors } = specFromForm(fields, raw);
    const show = (field: string, text: string) => {
      messages[field].textContent = text;
      controls[field].setAttribute('aria-invalid', 'true');
    };
    if (Object.keys(errors).length) {
      Object.entries(errors).forEach(([k, v]) => show(k, v));
      controls[Object.keys(errors)[0]].focus();
      return;
    }
    try {
      const body = {
        kind,
        spec,
        name: name.value.trim() || undefined,
        tags: tags.value
          .split(',')
          .map((t) => t.trim())
          .filter(Boolean),
      };
      const job = await api<Job>('/v1/jobs', { body });
      location.hash = buildRoute('run', job.id);
    } catch (err) {
      if (err instanceof ApiError && err.status === 422) {
        const by = errorsByField(err.problem);
        Object.entries(by.fields).forEach(([k, v]) =>
          messages[k] ? show(k, v.join('; ')) : by.other.push(`/spec/${k}: ${v.join('; ')}`),
        );
        general.replaceChildren(
          h('p', { class: 'error', role: 'alert' }, err.message, ...by.other.map((o) => h('div', {}, o))),
        );
        const first = Object.keys(by.fields).find((k) => controls[k]);
        if (first) controls[first].focus();
      } else general.replaceChildren(errorBox(err));
    }
  });
  out.append(form);
  return out;
}

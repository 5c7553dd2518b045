// One run: its state (polled while live), spec, summary, the kind's plots, and actions.
import { h, fmt, errorBox } from '../dom';
import { api, canWrite } from '../api';
import { align, buildRoute, Cell, column, findTables, fkFitViews, formatEta, isNum, limitsByUnit, missionCases, prototypeView, rmseTable, Table, trainingCurve, unitOf } from '../shape';
import { plot, COLORS, LINE_RED } from '../plot';
import { virtualTable } from '../vtable';
import type { Ctx } from '../main';

export async function runPage(ctx: Ctx): Promise<HTMLElement> {
  const id = ctx.id!;
  const root = h('section', { class: 'run' });
  let timer = 0;
  ctx.onLeave(() => clearTimeout(timer));
  const draw = async () => {
    const job = await api(`/v1/jobs/${id}`);
    const live = job.state === 'queued' || job.state === 'running';
    const result = job.state === 'succeeded' ? await api(`/v1/jobs/${id}/result`) : null;
    root.replaceChildren(...header(job, ctx, draw), ...(result ? resultViews(job.kind, result, id, job) : liveViews(job)),
      h('details', { open: !result }, h('summary', {}, 'Spec (normalised, presets expanded)'), specTable(job.spec)));
    if (live) timer = window.setTimeout(() => void draw().catch((e) => root.append(errorBox(e))), 1000);
  };
  await draw();
  return root;
}

function header(job: any, ctx: Ctx, redraw: () => Promise<void>): HTMLElement[] {
  const live = job.state === 'queued' || job.state === 'running';
  const out: HTMLElement[] = [
    h('h1', {}, job.name || job.id),
    h('p', {}, h('span', { class: `state ${job.state}` }, job.state), ` ${job.kind} · ${job.id} · created ${job.created_at} by ${job.created_by ?? 'local'}`,
      live ? h('span', {}, ' ', h('progress', { max: 1, value: job.progress ?? 0, 'aria-label': 'progress' }), ` ${Math.round((job.progress ?? 0) * 100)} % ${formatEta(job.eta_s)} ${job.phase ?? ''}`) : ''),
  ];
  if (job.error) out.push(h('p', { class: 'error', role: 'alert' }, `${job.error.reason}: ${job.error.detail ?? job.error.title}`));
  const actions = h('div', { class: 'toolbar' }, h('a', { href: buildRoute('compare', null, { ids: job.id }) }, 'Compare with…'));
  if (canWrite(ctx.who)) {
    actions.append(h('a', { href: buildRoute('submit', null, { kind: job.kind, from: job.id }) }, 'Run again with changes'));
    if (live) actions.append(h('button', { type: 'button', onclick: async () => { await api(`/v1/jobs/${job.id}/cancel`, { method: 'POST' }); await redraw(); } }, 'Cancel'));
    out.push(actions, editForm(job, redraw));
  } else out.push(actions);
  return out;
}

// Retag and note (PATCH; spec and result are immutable).
function editForm(job: any, redraw: () => Promise<void>): HTMLElement {
  const name = h('input', { id: 'e-name', value: job.name ?? '' });
  const tags = h('input', { id: 'e-tags', value: (job.tags ?? []).join(', ') });
  const note = h('textarea', { id: 'e-note', rows: 2 }, job.note ?? '');
  const msg = h('span', { 'aria-live': 'polite' });
  return h('details', {}, h('summary', {}, 'Name, tags, note'),
    h('form', { class: 'edit', onsubmit: async (e: Event) => {
      e.preventDefault();
      try {
        await api(`/v1/jobs/${job.id}`, { method: 'PATCH', body: { name: name.value, tags: tags.value.split(',').map((t) => t.trim()).filter(Boolean), note: note.value } });
        await redraw();
      } catch (err) { msg.replaceChildren(errorBox(err)); }
    } },
    h('div', { class: 'field' }, h('label', { for: 'e-name' }, 'Name'), name),
    h('div', { class: 'field' }, h('label', { for: 'e-tags' }, 'Tags (comma separated)'), tags),
    h('div', { class: 'field' }, h('label', { for: 'e-note' }, 'Note'), note),
    h('button', { type: 'submit' }, 'Save'), msg));
}

function specTable(spec: unknown): HTMLElement {
  const rows: HTMLElement[] = [];
  const walk = (v: unknown, path: string) => {
    if (v !== null && typeof v === 'object' && !(Array.isArray(v) && v.every((x) => typeof x !== 'object'))) {
      for (const [k, x] of Object.entries(v as object)) walk(x, `${path}/${k}`);
    } else {
      const name = path.split('/').pop() ?? '';
      rows.push(h('tr', {}, h('th', { scope: 'row' }, path), h('td', {}, fmt(v)), h('td', {}, unitOf(name))));
    }
  };
  walk(spec, '');
  return h('table', { class: 'spec' }, h('thead', {}, h('tr', {}, h('th', { scope: 'col' }, 'field'), h('th', { scope: 'col' }, 'value'), h('th', { scope: 'col' }, 'unit'))), h('tbody', {}, ...rows));
}

export function resultViews(kind: string, r: any, id: string, job: any = null): HTMLElement[] {
  const out: HTMLElement[] = [h('p', { class: 'summary' }, r.summary ?? '')];
  const views: Record<string, () => HTMLElement[]> = {
    mission_check: () => missionViews(r, id),
    motor_run: () => motorViews(r, id),
    tension_sweep: () => tensionSweepViews(r, id),
    boom_statics: () => boomViews(r, id),
    fk_poly: () => fkPolyViews(r, id),
    nn_fk: () => nnFkViews(job, r, id),
    assumed_modes: () => assumedModesViews(r, id),
    prototype_compare: () => prototypeViews(r, id),
  };
  out.push(...(views[kind] ?? (() => genericViews(r, id)))());
  return out;
}

export function missionTorquePlot(r: any, file: string, title = 'Pitch/yaw torque vs tension'): HTMLElement {
  const cases = missionCases(r);
  const required = [...new Set(cases.map((c) => c.requiredTorque))];
  const which = (v: number) => (required.length > 1 ? ` (${cases.filter((c) => c.requiredTorque === v).map((c) => c.name).join(', ')})` : '');
  return plot({
    title, xLabel: 'tension [N]', yLabel: 'torque [N·m]', file,
    series: cases.map((c, i) => ({ label: c.binding ? `${c.name} (binding)` : c.name, color: COLORS[i], width: c.binding ? 3.5 : 1.5 })),
    data: align(cases.map((c) => ({ x: c.tension, y: c.torque }))),
    hlines: required.map((v) => ({ value: v, label: `margin ${r.margin} × requirement${which(v)} = ${fmt(v)} N·m`, color: LINE_RED })),
    // The tension found for each reachable case; the binding one is labelled.
    markers: cases.filter((c) => c.requiredTension !== null).map((c) => ({ x: c.requiredTension!, y: c.requiredTorque, label: c.binding ? `found ${fmt(c.requiredTension)} N (${c.name})` : '' })),
  });
}

function missionViews(r: any, id: string): HTMLElement[] {
  const out = [h('p', { class: `outcome ${r.outcome}` }, `Outcome: ${r.outcome}`, ` · required tension ${fmt(r.required_tension_n)} N · binding ${r.binding?.pitch_yaw ?? '—'}`), missionTorquePlot(r, `${id}-torque`)];
  const roll = (r.roll ?? []) as any[];
  if (roll.length) {
    out.push(plot({
      title: 'Roll torque vs twist', xLabel: 'twist [deg]', yLabel: 'roll torque [N·m]', file: `${id}-roll`,
      series: roll.map((c, i) => ({ label: c.case === r.binding?.roll ? `${c.case} (binding)` : c.case, color: COLORS[i], width: c.case === r.binding?.roll ? 3.5 : 1.5 })),
      data: align(roll.map((c) => ({ x: column(c.curve, 'twist_deg'), y: column(c.curve, 'torque_nm') }))),
      hlines: [...new Set(roll.map((c) => c.required_torque_nm))].map((v) => ({ value: v, label: `required ${fmt(v)} N·m` })),
    }));
  }
  const rows = (r.pitch_yaw ?? []).map((c: any) => [c.case, c.reachable ? 'yes' : 'no', c.required_tension_n, c.cable_displacement_m, c.boom_displacement_m, c.normal_force_loss_pct]);
  out.push(h('h2', {}, 'Thrust loss per case'), smallTable(['case', 'reachable', 'tension [N]', 'cable stroke [m]', 'boom deflection [m]', 'thrust loss [%]'], rows, (row) => row[0] === r.binding?.pitch_yaw));
  return out;
}

// A short table in the page (a handful of rows; long ones use virtualTable); `highlight` marks rows.
function smallTable(columns: string[], rows: Cell[][], highlight: (row: Cell[]) => boolean = () => false, caption?: string): HTMLElement {
  return h('table', { class: 'data' }, caption ? h('caption', {}, caption) : null, h('thead', {}, h('tr', {}, ...columns.map((t) => h('th', { scope: 'col' }, t)))),
    h('tbody', {}, ...rows.map((row) => h('tr', { class: highlight(row) ? 'binding' : '' }, ...row.map((v) => h('td', {}, fmt(v)))))));
}

const axisLabel = (name: string) => (unitOf(name) ? `${name} [${unitOf(name)}]` : name);

// fk_poly: per chosen output, the samples and the fit over them, and the residuals (§3.2).
function fkPolyViews(r: any, id: string): HTMLElement[] {
  const out: HTMLElement[] = [];
  for (const v of fkFitViews(r)) {
    const stem = `${id}-${v.y}-vs-${v.x}`;
    out.push(h('h2', {}, `${v.y}: order ${v.order} in ${v.x} (${v.nodes} nodes)`), h('p', {}, v.equation, v.r2 === null ? '' : ` · R² ${fmt(v.r2)}`),
      plot({ title: `${v.y} vs ${v.x}: data and fit`, xLabel: axisLabel(v.x), yLabel: axisLabel(v.y), file: stem,
        series: [{ label: `data (${v.nodes})`, width: 0 }, { label: `order-${v.order} fit` }], data: [v.xs, v.data, v.fit] }),
      plot({ title: `${v.y} fit residual`, xLabel: axisLabel(v.x), yLabel: `data − fit${unitOf(v.y) ? ` [${unitOf(v.y)}]` : ''}`, file: `${stem}-residual`,
        series: [{ label: 'residual' }], data: [v.xs, v.residual], hlines: [{ value: 0, label: 'zero', color: '#57606a' }] }));
  }
  for (const t of (r.tables ?? []) as any[]) out.push(h('h2', {}, `${t.title ?? 'Table'}${t.nodes && !String(t.title).includes(t.nodes) ? ` (${t.nodes} nodes)` : ''}`), smallTable(t.columns, t.rows));
  if (r.unit_norm?.note) out.push(h('p', {}, `Unit quaternion check: ${r.unit_norm.note}`));
  return out;
}

// nn_fk: the training curve (drawn from the live report while training) and validation RMSE.
function trainingPlot(job: any, r: any, id: string): HTMLElement | null {
  const data = trainingCurve(job, r);
  if (!data) return null;
  return plot({ title: 'Training curve', xLabel: 'epoch', yLabel: 'loss (standardised half-MSE, Eq 3.17)', file: `${id}-training`,
    series: [{ label: 'training_loss' }, { label: 'validation_loss' }], data });
}
function nnFkViews(job: any, r: any, id: string): HTMLElement[] {
  const out: HTMLElement[] = [];
  const curve = trainingPlot(job, r, id);
  if (curve) out.push(curve);
  const t = rmseTable(r.validation_rmse);
  out.push(h('h2', {}, 'Validation RMSE per output'), smallTable(t.columns, t.rows, (row) => row[0] === 'mean'));
  const d = r.dataset ?? {};
  out.push(h('p', {}, `Data: ${d.training ?? '?'} training and ${d.validation ?? '?'} validation samples (${d.distribution ?? ''}), ${d.unconverged ?? 0} unconverged dropped; ${r.training?.parameters ?? '?'} parameters, ${r.training?.optimizer ?? ''}.`));
  return out;
}
// While a job runs: what its live report can draw (an nn_fk training curve so far).
function liveViews(job: any): HTMLElement[] {
  if (job.kind !== 'nn_fk' || !job.live?.curve) return [];
  const p = trainingPlot(job, null, job.id);
  return p ? [h('p', {}, `Epoch ${job.live.epoch} of ${job.live.epochs}: training loss ${fmt(job.live.training_loss)}, validation loss ${fmt(job.live.validation_loss)}`), p] : [];
}

// assumed_modes: the tip transient with its fitted envelope, and the equilibrium against statics.
function assumedModesViews(r: any, id: string): HTMLElement[] {
  const t: Table = r.series;
  const statics = ((r.statics_comparison ?? []) as any[]).filter((c) => isNum(c.tip_deflection_m));
  const hlines = [{ value: r.equilibrium_m, label: `assumed-modes equilibrium ${fmt(r.equilibrium_m)} m`, color: '#1a7f37' }];
  if (statics[0]) hlines.push({ value: statics[0].tip_deflection_m, label: `statics (${statics[0].model}) ${fmt(statics[0].tip_deflection_m)} m`, color: LINE_RED });
  const out = [plot({ title: 'Tip transient', xLabel: 'time [s]', yLabel: 'tip deflection [m]', file: `${id}-transient`,
    series: [{ label: 'tip_m' }, { label: 'envelope upper_m', dash: [6, 4] }, { label: 'envelope lower_m', dash: [6, 4] }],
    data: [column(t, 'time_s') as number[], column(t, 'tip_m'), column(t, 'upper_m'), column(t, 'lower_m')], hlines: hlines.filter((l) => isNum(l.value)) })];
  if (r.envelope?.message) out.push(h('p', {}, `Envelope: ${r.envelope.message}${r.envelope.valid ? ` (u_eq ± b·e^(−c t), b ${fmt(r.envelope.b)} m, c ${fmt(r.envelope.c)} 1/s)` : ''}`));
  out.push(h('h2', {}, 'Equilibrium vs statics'), smallTable(['model', 'tip deflection [m]', 'assumed modes − statics [m]', 'beam theory − statics [m]', 'relative difference'],
    statics.map((c) => [c.model, c.tip_deflection_m, c.assumed_modes_minus_statics_m, c.beam_theory_minus_statics_m, c.relative_difference]), () => false,
    `beam theory ${fmt(r.beam_theory_m)} m, assumed modes ${fmt(r.equilibrium_m)} m`));
  return out;
}

// prototype_compare: model vs measured per set point (thesis ch. 4).
function prototypeViews(r: any, id: string): HTMLElement[] {
  const v = prototypeView(r);
  const over = (key: 'tip' | 'torque', title: string, yLabel: string) => {
    const pts = [{ x: v.curve.motor, y: v.curve[key] }, { x: v.measured.motor, y: v.measured[key] }, { x: v.simulated.motor, y: v.simulated[key] }];
    const series: { label: string; width?: number; color?: string }[] = [{ label: 'model' }, { label: 'measured', width: 0, color: LINE_RED }, { label: 'model at set points', width: 0, color: '#1a7f37' }];
    if (v.thesis.motor.length) { pts.push({ x: v.thesis.motor, y: v.thesis[key] }); series.push({ label: 'thesis simulation', width: 0, color: '#8250df' }); }
    return plot({ title, xLabel: 'motor angle [rad]', yLabel, file: `${id}-${key}`, series, data: align(pts) });
  };
  const rows = ((r.set_points ?? []) as any[]).map((p) => [p.set_point_rev, p.measured?.tip_deflection_m, p.simulated?.tip_deflection_m, p.error?.tip_deflection_m, p.measured?.torque_nm, p.simulated?.torque_nm, p.error?.torque_nm]);
  const d = r.disagreement ?? {};
  return [over('tip', 'Tip deflection vs motor angle', 'tip deflection [m]'), over('torque', 'Motor torque vs motor angle', 'torque [N·m]'),
    h('h2', {}, 'Per set point'), smallTable(['set point [rev]', 'measured tip [m]', 'model tip [m]', 'tip error [m]', 'measured torque [N·m]', 'model torque [N·m]', 'torque error [N·m]'], rows),
    h('p', {}, `Mean tip error ${fmt(d.mean_tip_error_m)} m (thesis ${fmt(d.thesis_mean_tip_error_m)} m), mean torque error ${fmt(d.mean_torque_error_nm)} N·m (thesis ${fmt(d.thesis_mean_torque_error_nm)} N·m) over ${d.set_points_compared ?? '?'} set points.`)];
}

function motorViews(r: any, id: string): HTMLElement[] {
  const t: Table = r.series;
  const x = column(t, 't_s') as number[];
  const limits = limitsByUnit(r);
  const group = (title: string, cols: string[], yLabel: string, unit?: string): HTMLElement => plot({
    title, xLabel: 'time [s]', yLabel, file: `${id}-${cols[0]}`,
    series: cols.map((c) => ({ label: c })), data: [x, ...cols.map((c) => column(t, c))],
    hlines: unit ? (limits[unit] ?? []).map((l) => ({ value: l.limit, label: `${l.name} ${fmt(l.limit)} ${unit}${l.exceeded ? ' (exceeded)' : ''}` })) : [],
    // Where each exceeded limit was first crossed.
    markers: unit ? (r.limits ?? []).filter((l: any) => l.unit === unit && l.exceeded && isNum(l.first_exceeded_s)).map((l: any) => ({ x: l.first_exceeded_s, y: l.limit, label: `${l.name} exceeded` })) : [],
  });
  const exceeded = (r.limits ?? []).filter((l: any) => l.exceeded);
  return [
    h('p', {}, exceeded.length ? h('span', { class: 'error' }, `Limits exceeded: ${exceeded.map((l: any) => `${l.name} (peak ${fmt(l.peak)} ${l.unit} at ${fmt(l.peak_time_s)} s, first ${fmt(l.first_exceeded_s)} s)`).join('; ')}`) : 'No hardware limit exceeded.'),
    group('Position', ['position_rad'], 'position [rad]'),
    group('Velocity', ['velocity_rad_s'], 'velocity [rad/s]'),
    group('Currents', ['iq_a', 'id_a'], 'current [A]', 'A'),
    group('Voltages', ['vq_v', 'vd_v'], 'voltage [V]', 'V'),
    group('Torques', ['torque_nm', 'load_torque_nm', 'friction_torque_nm'], 'torque [N·m]'),
    group('Power', ['input_power_w', 'mech_power_w', 'loss_power_w'], 'power [W]', 'W'),
  ];
}

function tensionSweepViews(r: any, id: string): HTMLElement[] {
  const sweeps = (r.sweeps ?? []) as any[];
  const label = (s: any) => `${s.model}, r = ${s.cable_radius_m} m`;
  const over = (col: string, title: string, yLabel: string) => plot({
    title, xLabel: 'tension [N]', yLabel, file: `${id}-${col}`,
    series: sweeps.map((s) => ({ label: label(s) })),
    data: align(sweeps.map((s) => ({ x: column(s.table, 'tension_n'), y: column(s.table, col) }))),
  });
  return [over('tip_deflection_m', 'Tip deflection vs tension', 'tip deflection [m]'), over('cable_displacement_m', 'Cable displacement vs tension', 'cable displacement [m]')];
}

function boomViews(r: any, id: string): HTMLElement[] {
  const bb = (r.backbone_m ?? []) as number[][];
  const disks = (r.disks_m ?? []) as number[][];
  const s = align([{ x: bb.map((p) => p[2]), y: bb.map((p) => p[0]) }, { x: disks.map((p) => p[2]), y: disks.map((p) => p[0]) }]);
  return [plot({ title: 'Deformed backbone, side view (x1–x3)', xLabel: 'x3 [m]', yLabel: 'x1 [m]', file: `${id}-backbone`, series: [{ label: 'backbone' }, { label: 'disks', width: 0 }], data: s }),
    h('p', {}, `Tip deflection ${fmt(r.tip_deflection_m)} m, twist ${fmt(r.tip_twist_rad)} rad, ${r.verdict?.message ?? ''}`)];
}

// Kinds without a dedicated view: every numeric table in the result, plotted over its first column.
function genericViews(r: any, id: string): HTMLElement[] {
  const out: HTMLElement[] = [];
  for (const { path, table } of findTables(r).slice(0, 8)) {
    const numeric = table.columns.filter((c) => column(table, c).some(isNum));
    out.push(h('h2', {}, path || '/'));
    if (numeric.length >= 2) {
      const [x, ...ys] = numeric;
      const data = align(ys.slice(0, 6).map((c) => ({ x: column(table, x), y: column(table, c) })));
      out.push(plot({ title: path, xLabel: x, yLabel: ys.length === 1 ? ys[0] : 'value', file: `${id}${path.replace(/\//g, '-')}`, series: ys.slice(0, 6).map((c) => ({ label: c })), data }));
    }
    out.push(virtualTable(table.columns, table.rows, { height: 220 }));
  }
  if (!out.length) out.push(h('pre', {}, JSON.stringify(r, null, 2)));
  return out;
}

// Axis ticks shared by the canvas (uPlot) and the SVG export: round values (1, 2 or 5 × 10^k
// apart, or the decades of a log axis) whose labels are those values, written to the precision
// the step needs (a 2.5 step is never labelled 3).

// About `count` round ticks inside [min, max].
export function niceTicks(min: number, max: number, count = 6): number[] {
  if (!(max > min) || !Number.isFinite(min) || !Number.isFinite(max)) return Number.isFinite(min) ? [min] : [];
  const raw = (max - min) / Math.max(1, count);
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw * (1 - 1e-12))!;
  const out: number[] = [];
  for (let i = Math.ceil(min / step - 1e-9); i * step <= max + step * 1e-9; ++i) {
    const v = i * step;
    out.push(Math.abs(v) < step * 1e-9 ? 0 : Number(v.toPrecision(12)));
  }
  return out;
}

// Ticks of a log10 axis: the decades inside [min, max] (min > 0); with fewer than three decades
// (two ticks say little), 1, 2 and 5 × 10^k; with many, every 2nd or 5th decade.
export function logTicks(min: number, max: number): number[] {
  if (!(min > 0) || !(max > min) || !Number.isFinite(max)) return [];
  const k0 = Math.ceil(Math.log10(min) - 1e-9),
    k1 = Math.floor(Math.log10(max) + 1e-9);
  const decades: number[] = [];
  const every = k1 - k0 > 16 ? 5 : k1 - k0 > 8 ? 2 : 1;
  for (let k = k0; k <= k1; ++k) if (k % every === 0) decades.push(Number((10 ** k).toPrecision(12)));
  if (decades.length >= 3) return decades;
  const out: number[] = [];
  for (let k = k0 - 1; k <= k1; ++k)
    for (const m of [1, 2, 5]) {
      const v = Number((m * 10 ** k).toPrecision(12));
      if (v >= min * (1 - 1e-9) && v <= max * (1 + 1e-9)) out.push(v);
    }
  return out;
}

// The fewest decimals that write `x` exactly (to 1e-9 relative), at most 12.
export function decimalsFor(x: number): number {
  const a = Math.abs(x);
  if (!Number.isFinite(a) || a === 0) return 0;
  for (let d = 0; d <= 12; ++d) {
    const s = a * 10 ** d;
    if (Math.abs(s - Math.round(s)) <= 1e-9 * Math.max(1, s)) return d;
  }
  return 12;
}

// Labels of ticks: plain decimals to the step's precision, or m.mmme±k (one exponent for the
// axis) when the values are tiny or huge. Each label, read as a number, is its tick's value.
export function tickLabels(ticks: number[], log = false): string[] {
  if (log) {
    return ticks.map((t) => {
      const k = Math.floor(Math.log10(t) + 1e-9);
      return k >= -4 && k <= 5 ? String(Number(t.toPrecision(12))) : `${Number((t / 10 ** k).toPrecision(12))}e${k}`;
    });
  }
  if (!ticks.length) return [];
  const step = ticks.length > 1 ? Math.abs(ticks[1] - ticks[0]) : Math.abs(ticks[0]) || 1;
  const big = Math.max(...ticks.map(Math.abs));
  // up to 4 decimals read plainly (0.0185); finer steps, or huge values, take an exponent
  if (big >= 1e6 || decimalsFor(Number(step.toPrecision(12))) > 4) {
    const e = Math.floor(Math.log10(big || step));
    const d = Math.min(12, decimalsFor(Number((step / 10 ** e).toPrecision(12))));
    return ticks.map((t) => (t === 0 ? '0' : `${(t / 10 ** e).toFixed(d)}e${e}`));
  }
  const d = decimalsFor(Number(step.toPrecision(12)));
  return ticks.map((t) => {
    const s = t.toFixed(d);
    return /^-0(\.0*)?$/.test(s) ? s.slice(1) : s;
  });
}

// How many ticks fit along an axis of `px` pixels (one per 80 px across, 45 px up).
export function tickCount(px: number, horizontal: boolean): number {
  return Math.max(2, Math.floor(px / (horizontal ? 80 : 45)));
}

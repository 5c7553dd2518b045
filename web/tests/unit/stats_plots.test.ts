import { describe, expect, it } from 'vitest';
import { niceTicks } from '../../src/axis';
import {
  convergenceData,
  defaultThreshold,
  histogram,
  histogramLines,
  histogramYRange,
  roundStep,
  sobolRange,
  sobolSvg,
  statisticsCsv,
  StatisticsDoc,
} from '../../src/stats_plots';

describe('roundStep', () => {
  it('rounds up to 1, 2 or 5 × 10^k', () => {
    expect(roundStep(0.7)).toBe(1);
    expect(roundStep(1.3)).toBe(2);
    expect(roundStep(3)).toBe(5);
    expect(roundStep(0.0021)).toBe(0.005);
    expect(roundStep(5)).toBe(5);
    expect(roundStep(60)).toBe(100);
  });
});

describe('histogram', () => {
  it('bins on round edges, every value counted once, edges half-open', () => {
    const values = Array.from({ length: 100 }, (_, i) => 70 + i * 0.35); // 70 … 104.65
    const hist = histogram(values);
    expect(hist.step).toBe(5); // (104.65 − 70) / 10 bins → 3.465 → 5
    expect(hist.edges[0]).toBe(70);
    expect(hist.edges[hist.edges.length - 1]).toBe(105);
    expect(hist.edges).toEqual([70, 75, 80, 85, 90, 95, 100, 105]);
    expect(hist.counts.reduce((a, b) => a + b, 0)).toBe(100);
    // the same counts by hand, [lo, hi) per bin
    const byHand = hist.edges
      .slice(0, -1)
      .map((lo, i) => values.filter((v) => v >= lo && v < hist.edges[i + 1]).length);
    expect(hist.counts).toEqual(byHand);
  });
  it('puts a value on an edge into the bin above it (the maximum too)', () => {
    const hist = histogram([0, 1, 2, 3, 4, 5, 6, 7, 8, 10]);
    expect(hist.step).toBe(2);
    expect(hist.edges).toEqual([0, 2, 4, 6, 8, 10, 12]);
    expect(hist.counts).toEqual([2, 2, 2, 2, 1, 1]);
  });
  it('survives small steps without floating-point drift in the edges', () => {
    const hist = histogram([0.017, 0.0175, 0.018, 0.0201, 0.022, 0.0234]);
    expect(hist.edges.every((e) => Number(e.toPrecision(10)) === e)).toBe(true);
    expect(hist.counts.reduce((a, b) => a + b, 0)).toBe(6);
    expect(hist.edges[0]).toBeLessThanOrEqual(0.017);
    expect(hist.edges[hist.edges.length - 1]).toBeGreaterThan(0.0234);
  });
  it('skips nulls and non-finite values; one bin when all are equal; nothing when empty', () => {
    expect(histogram([null, NaN, Infinity]).counts).toEqual([]);
    const one = histogram([3, 3, null, 3]);
    expect(one.counts).toEqual([3]);
    expect(one.edges[0]).toBeLessThanOrEqual(3);
    expect(one.edges[1]).toBeGreaterThan(3);
  });
});

describe('histogramYRange', () => {
  const of = (counts: number[]) => ({ edges: [], counts, step: 1 });
  it('ends on a round tick at or above the tallest bin (55 samples: 0 … 60, not … 40)', () => {
    expect(histogramYRange(of([3, 55, 20]), 5)).toEqual([0, 60]);
    expect(niceTicks(0, 60, 5)).toEqual([0, 20, 40, 60]);
    expect(histogramYRange(of([45]), 5)).toEqual([0, 50]);
    expect(histogramYRange(of([40]), 5)).toEqual([0, 40]);
    expect(histogramYRange(of([]), 5)).toEqual([0, 1]);
  });
  it("whole-count steps, and the plot's ticks over the range end on its top, for any tallest bin", () => {
    for (let ticks = 2; ticks <= 10; ++ticks)
      for (let tallest = 1; tallest <= 1000; ++tallest) {
        const [lo, hi] = histogramYRange(of([0, tallest, 1]), ticks);
        expect(lo).toBe(0);
        expect(hi).toBeGreaterThanOrEqual(tallest);
        expect(Number.isInteger(hi)).toBe(true);
        const t = niceTicks(lo, hi, ticks);
        expect(t[t.length - 1]).toBe(hi);
        expect(hi - tallest).toBeLessThan(t[1] - t[0] || 1);
      }
  });
});

describe('histogramLines', () => {
  const hist = { edges: [0, 1, 2], counts: [4, 6], step: 1 };
  it('draws the outline as steps and the threshold as a vertical segment to the tallest bin', () => {
    const { data, thresholdDrawn } = histogramLines(hist, 1.5);
    expect(thresholdDrawn).toBe(true);
    expect(data[0]).toEqual([0, 0, 1, 1, 1.5, 1.5, 2, 2]);
    expect(data[1]).toEqual([0, 4, 4, 6, 6, 6, 6, 0]);
    expect(data[2]).toEqual([null, null, null, null, 0, 6, null, null]);
    // x never decreases (uPlot's aligned data)
    expect(data[0].every((x, i) => i === 0 || x >= data[0][i - 1])).toBe(true);
  });
  it('places a threshold below, on the top edge of and above the bins', () => {
    expect(histogramLines(hist, -0.5).data[0]).toEqual([-0.5, -0.5, 0, 0, 1, 1, 2, 2]);
    expect(histogramLines(hist, -0.5).data[1].slice(0, 2)).toEqual([null, null]);
    expect(histogramLines(hist, 2).data[0]).toEqual([0, 0, 1, 1, 2, 2, 2, 2]);
    expect(histogramLines(hist, 2.5).data[2].slice(-2)).toEqual([0, 6]);
  });
  it('leaves out a threshold far outside the histogram, and a missing one', () => {
    for (const t of [100, -5, null]) {
      const r = histogramLines(hist, t);
      expect(r.thresholdDrawn).toBe(false);
      expect(r.data[2].every((v) => v === null)).toBe(true);
      expect(r.data[0]).toEqual([0, 0, 1, 1, 2, 2]);
    }
  });
});

describe('defaultThreshold', () => {
  it('is the 90 % order statistic to two significant digits', () => {
    const values = Array.from({ length: 101 }, (_, i) => 70 + i * 0.3);
    expect(defaultThreshold(values)).toBe(97); // 70 + 90 · 0.3 = 97
    expect(defaultThreshold([null, 0.0123])).toBe(0.012);
    expect(defaultThreshold([null])).toBeNull();
  });
});

const doc: StatisticsDoc = {
  column: 'tension_n',
  count: 256,
  missing: 2,
  complete: true,
  mean: 87.1,
  sd: 8.9,
  quantiles: { '0.05': 74.2, '0.5': 86.4 },
  quantiles_ci95: { '0.05': [73.1, 75.0], '0.5': [85.9, 87.0] },
  exceedance: {
    above: 95,
    events: 47,
    trials: 256,
    probability: 47 / 256,
    ci95: [0.14, 0.236],
    method: 'wilson',
    missing_counts_as: 'event',
  },
  convergence: {
    columns: ['samples', 'probability', 'ci_low', 'ci_high'],
    rows: [
      [64, 0.2, 0.12, 0.31],
      [128, 0.19, 0.13, 0.27],
      [256, 47 / 256, 0.14, 0.236],
    ],
  },
  sobol: {
    '/spacecraft/boom/cable_radius_m': { first: 0.8, total: 0.83, first_ci95: [0.76, 0.84], total_ci95: [0.8, 0.86] },
    '/margin': { first: -0.01, total: 0.17, first_ci95: [-0.05, 0.03], total_ci95: [0.15, 0.19] },
  },
  sobol_base_samples: 64,
};

describe('convergenceData', () => {
  it('reads the columns by name', () => {
    const swapped = {
      ...doc,
      convergence: { columns: ['ci_high', 'samples', 'ci_low', 'probability'], rows: [[0.3, 64, 0.1, 0.2]] },
    };
    expect(convergenceData(swapped)).toEqual([[64], [0.2], [0.1], [0.3]]);
    expect(convergenceData(doc)![0]).toEqual([64, 128, 256]);
    expect(convergenceData({ ...doc, convergence: undefined })).toBeNull();
  });
});

describe('statisticsCsv', () => {
  it('writes every statistic as one row with its interval', () => {
    const lines = statisticsCsv(doc).trim().split('\n');
    expect(lines[0]).toBe('statistic,parameter,value,ci95_low,ci95_high');
    expect(lines).toContain('count,,256,,');
    expect(lines).toContain('missing,,2,,');
    expect(lines).toContain('quantile,0.05,74.2,73.1,75');
    expect(lines).toContain(`probability (wilson),above 95,${47 / 256},0.14,0.236`);
    expect(lines).toContain('events,above 95,47,,');
    expect(lines).toContain('convergence,128,0.19,0.13,0.27');
    expect(lines).toContain('sobol_first,/spacecraft/boom/cable_radius_m,0.8,0.76,0.84');
    expect(lines).toContain('sobol_total,/margin,0.17,0.15,0.19');
    expect(lines.length).toBe(1 + 5 + 2 + 3 + 3 + 4);
  });
  it('leaves out what the document has not', () => {
    const bare = statisticsCsv({ ...doc, exceedance: undefined, convergence: undefined, sobol: null, quantiles: null });
    expect(bare.trim().split('\n').length).toBe(6);
  });
});

describe('sobolSvg', () => {
  const bars = Object.entries(doc.sobol!).map(([name, s]) => ({ name, ...s }));
  it('ends the y axis on round ticks covering 0, the indices and the intervals', () => {
    const r = sobolRange(bars, 220);
    expect(r.y[0]).toBeLessThanOrEqual(-0.05);
    expect(r.y[1]).toBeGreaterThanOrEqual(0.86);
    expect(r.ticks[0]).toBe(r.y[0]);
    expect(r.ticks[r.ticks.length - 1]).toBe(r.y[1]);
    const step = r.ticks[1] - r.ticks[0];
    expect(r.ticks.every((t) => Math.abs(t / step - Math.round(t / step)) < 1e-9)).toBe(true);
  });
  it('draws two bars and two error bars per axis, heights proportional to the index', () => {
    const svg = sobolSvg("Sobol' indices of tension", bars);
    expect((svg.match(/<rect class="bar first"/g) ?? []).length).toBe(2);
    expect((svg.match(/<rect class="bar total"/g) ?? []).length).toBe(2);
    expect((svg.match(/<g class="errorbar/g) ?? []).length).toBe(4);
    expect(svg).toContain('class="y-label"');
    expect(svg).toContain("Sobol' index [-]");
    expect(svg).toContain('data-low="0.76" data-high="0.84"');
    const height = (cls: string, v: number) =>
      Number(new RegExp(`class="bar ${cls}" data-value="${v}"[^>]* height="([\\d.]+)"`).exec(svg)![1]);
    expect(height('first', 0.8) / height('total', 0.17)).toBeCloseTo(0.8 / 0.17, 1);
    expect(svg).toContain('class="zero"'); // a negative first-order estimate: the zero line
  });
  it('escapes the axis names', () => {
    expect(sobolSvg('t', [{ ...bars[0], name: '<a&b>' }])).toContain('&lt;a&amp;b&gt;');
  });
});

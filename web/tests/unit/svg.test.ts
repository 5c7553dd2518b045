import { describe, expect, it } from 'vitest';
import { decimate, escapeXml, heatmapSvg, labelX, niceTicks, plotSvg } from '../../src/svg';
import type { Heat } from '../../src/shape';

const count = (s: string, re: RegExp) => (s.match(re) ?? []).length;

describe('niceTicks', () => {
  it('gives round steps inside the range', () => {
    expect(niceTicks(0, 10, 5)).toEqual([0, 2, 4, 6, 8, 10]);
    expect(niceTicks(-0.013, 0.021, 6)).toEqual([-0.01, 0, 0.01, 0.02]);
  });
  it('survives an empty or non-finite range', () => {
    expect(niceTicks(3, 3)).toEqual([3]);
    expect(niceTicks(NaN, 1)).toEqual([]);
  });
});

describe('decimate', () => {
  it('keeps short series as they are', () => {
    expect(decimate([0, 1, 2], [5, null, 7], 0, 2, 100)).toEqual([
      [0, 5],
      [1, null],
      [2, 7],
    ]);
  });
  it("keeps each pixel column's extremes of a long trace", () => {
    const n = 100000;
    const xs = Array.from({ length: n }, (_, i) => i / n);
    const ys = xs.map((x, i) => Math.sin(40 * x) + (i === 54321 ? 9 : 0)); // one spike
    const out = decimate(xs, ys, 0, 1, 500);
    expect(out.length).toBeLessThanOrEqual(4 * 500 + 4);
    const yOut = out.map(([, y]) => y as number);
    expect(Math.max(...yOut)).toBe(Math.max(...ys));
    expect(Math.min(...yOut)).toBe(Math.min(...ys));
    expect(out[0]).toEqual([xs[0], ys[0]]);
    expect(out[out.length - 1]).toEqual([xs[n - 1], ys[n - 1]]);
    for (let i = 1; i < out.length; ++i) expect(out[i][0]).toBeGreaterThan(out[i - 1][0]);
  });
  it('keeps gaps as gaps', () => {
    const xs = Array.from({ length: 5000 }, (_, i) => i);
    const ys = xs.map((x) => (x === 2500 ? null : x));
    expect(decimate(xs, ys, 0, 4999, 100).filter(([, y]) => y === null)).toEqual([[2500, null]]);
  });
});

describe('plotSvg', () => {
  const svg = plotSvg({
    title: 'Torque <pitch & yaw>',
    xLabel: 'tension [N]',
    yLabel: 'torque [N·m]',
    series: [
      { label: 'sia0', color: '#0969da' },
      { label: 'sia35', color: '#bf3989', dash: [4, 2] },
    ],
    data: [
      [0, 50, 100],
      [0, 0.5, 1],
      [0, null, 2],
    ],
    x: [0, 100],
    y: [0, 2.1],
    hlines: [
      { value: 1.2, label: 'margin 2 × requirement', color: '#d1242f' },
      { value: 40, label: 'off the plot', color: '#d1242f' },
    ],
    markers: [{ x: 84.5, y: 1.2, label: '84.5 N', color: '#d1242f' }],
  });
  it('is one svg element with escaped text', () => {
    expect(svg.startsWith('<svg xmlns="http://www.w3.org/2000/svg"')).toBe(true);
    expect(svg.trim().endsWith('</svg>')).toBe(true);
    expect(svg).toContain('Torque &lt;pitch &amp; yaw&gt;');
    expect(svg).not.toMatch(/<pitch/);
  });
  it('draws a path per series, breaking at gaps, with axis labels and legend', () => {
    expect(count(svg, /<path class="series"/g)).toBe(2);
    expect(svg).toMatch(/data-label="sia0" d="M78 258L351 203.71L624 149.43"/);
    expect(svg).toMatch(/data-label="sia35" d="M78 258M624 40.86"/);
    expect(svg).toContain('stroke-dasharray="4 2"');
    expect(svg).toContain('>tension [N]</text>');
    expect(svg).toContain('>torque [N·m]</text>');
    expect(count(svg, /<g class="legend">/g)).toBe(1);
  });
  it('draws reference lines inside the range only, and the markers', () => {
    expect(count(svg, /<g class="hline">/g)).toBe(1);
    expect(svg).toContain('margin 2 × requirement');
    expect(svg).not.toContain('off the plot');
    expect(svg).toContain('>84.5 N</text>');
  });
});

describe('plotSvg points-only series', () => {
  it('draws a width-0 series as dots, as the canvas does', () => {
    const svg = plotSvg({
      title: 't',
      xLabel: 'x',
      yLabel: 'y',
      series: [{ label: 'disks', color: '#000', width: 0 }],
      data: [
        [0, 1, 2],
        [0, null, 1],
      ],
      x: [0, 2],
      y: [0, 1],
    });
    expect(count(svg, /<circle /g)).toBe(2);
    expect(count(svg, /<path class="series"/g)).toBe(0);
  });
});

describe('heatmapSvg', () => {
  it('draws one rect per cell, with a title naming it', () => {
    const heat: Heat = {
      xs: [1, 2, 3],
      ys: [10, 20],
      values: [
        [0, 1, null],
        [1, 1, 0],
      ],
      min: 0,
      max: 1,
      categories: ['fail', 'pass'],
    } as Heat;
    const svg = heatmapSvg(heat, 'radius', 'length', 'outcome', (v) => (v ? '#1a7f37' : '#d1242f'));
    expect(count(svg, /<rect class="cell"/g)).toBe(6);
    expect(svg).toContain('<title>radius 3, length 10: no value</title>');
    expect(svg).toContain('<title>radius 2, length 20: pass</title>');
    expect(svg).toContain('>pass</text>');
  });
});

describe('escapeXml', () => {
  it('escapes the five XML characters', () => {
    expect(escapeXml(`<a href="x">'&'</a>`)).toBe('&lt;a href=&quot;x&quot;&gt;&apos;&amp;&apos;&lt;/a&gt;');
  });
});

describe('labelX', () => {
  it('puts the label of a line close to a labelled one after it, others at the start', () => {
    const drawn = [
      { y: 100, end: 180 },
      { y: 200, end: 400 },
    ];
    expect(labelX(drawn, 105, 14, 10, 12)).toBe(192);
    expect(labelX(drawn, 150, 14, 10, 12)).toBe(10);
    expect(labelX([], 100, 14, 10, 12)).toBe(10);
  });
  it("keeps close reference lines' labels apart in the SVG", () => {
    const svg = plotSvg({
      title: 't',
      xLabel: 'x',
      yLabel: 'y',
      series: [{ label: 's', color: '#000' }],
      data: [
        [0, 1],
        [0, 1],
      ],
      x: [0, 1],
      y: [0, 1],
      hlines: [
        { value: 0.5, label: 'equilibrium', color: '#0a0' },
        { value: 0.501, label: 'statics', color: '#a00' },
      ],
    });
    const xs = [...svg.matchAll(/<g class="hline">.*?<text x="([\d.]+)"/g)].map((m) => Number(m[1]));
    expect(xs.length).toBe(2);
    expect(xs[1]).toBeGreaterThanOrEqual(xs[0] + 6.5 * 'equilibrium'.length);
  });
});

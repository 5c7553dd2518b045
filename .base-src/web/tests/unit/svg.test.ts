import { describe, expect, it } from 'vitest';
import {
  Box,
  decimate,
  equalRanges,
  escapeXml,
  estimate,
  heatmapSvg,
  niceTicks,
  overlaps,
  placeLabel,
  plotSvg,
  textBox,
} from '../../src/svg';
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
    // The plot box is in the root's data-* attributes; x 0..100 and y 0..2.1 span it.
    const [left, top, pw, ph] = ['left', 'top', 'pw', 'ph'].map((k) =>
      Number(new RegExp(`data-${k}="([\\d.]+)"`).exec(svg)![1]),
    );
    const px = (x: number, y: number) =>
      `${Math.round((left + (x / 100) * pw) * 100) / 100} ${Math.round((top + ph - (y / 2.1) * ph) * 100) / 100}`;
    expect(svg).toContain(`data-label="sia0" d="M${px(0, 0)}L${px(50, 0.5)}L${px(100, 1)}"`);
    expect(svg).toContain(`data-label="sia35" d="M${px(0, 0)}M${px(100, 2)}"`);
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

describe('label placement', () => {
  it("keeps close reference lines' labels apart in the SVG", () => {
    const svg = plotSvg({
      title: 't',
      xLabel: 'x [m]',
      yLabel: 'y [m]',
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
      markers: [{ x: 0.05, y: 0.5, label: 'found 0.05 m', color: '#a00' }],
    });
    const labels = /<g class="labels">(.*?)<\/g>/.exec(svg)![1];
    const boxes = [...labels.matchAll(/<text x="([\d.]+)" y="([\d.]+)"[^>]*>([^<]*)</g)].map((m) =>
      textBox(Number(m[1]), Number(m[2]), estimate(m[3], 12), 12),
    );
    expect(boxes.length).toBe(3);
    for (let i = 0; i < boxes.length; ++i)
      for (let j = i + 1; j < boxes.length; ++j) expect(overlaps(boxes[i], boxes[j])).toBe(false);
  });
  it('takes the first free candidate, or none', () => {
    const taken: Box[] = [{ x: 0, y: 0, w: 10, h: 10 }];
    const bounds = { x: 0, y: 0, w: 100, h: 100 };
    expect(
      placeLabel(
        taken,
        [
          { x: 5, y: 5, w: 10, h: 10 },
          { x: 20, y: 0, w: 10, h: 10 },
        ],
        bounds,
      ),
    ).toEqual({ x: 20, y: 0, w: 10, h: 10 });
    expect(placeLabel(taken, [{ x: 95, y: 0, w: 10, h: 10 }], bounds)).toBeNull();
    expect(taken.length).toBe(2);
  });
  it('moves a label that would not fit into a note under the plot', () => {
    const svg = plotSvg({
      title: 't',
      xLabel: 'x [m]',
      yLabel: 'y [m]',
      series: [{ label: 's', color: '#000' }],
      data: [
        [0, 1],
        [0, 1],
      ],
      x: [0, 1],
      y: [0, 1],
      width: 200,
      hlines: [{ value: 0.5, label: 'a label far too long for a plot two hundred pixels wide', color: '#a00' }],
    });
    expect(svg).toContain('class="note"');
  });
});

describe('equal scaling', () => {
  it('widens one range so a unit is as long on both axes', () => {
    const e = equalRanges([0, 10], [0, 1], 500, 250);
    expect((e.x[1] - e.x[0]) / 500).toBeCloseTo((e.y[1] - e.y[0]) / 250, 12);
    expect(e.x).toEqual([0, 10]);
    expect((e.y[0] + e.y[1]) / 2).toBeCloseTo(0.5, 12);
  });
});

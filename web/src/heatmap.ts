// Heatmap of a sweep column over two axes, drawn on a canvas (one rect per cell), with axis
// labels, a legend (categories or the colour ramp's range) and PNG/SVG/CSV export.
import { h, download, downloadText, fmt } from './dom';
import { Heat, rampColor, categoryColor, toCsv, Cell } from './shape';
import { HeatAxes, heatmapLayout, heatmapSvg, markStyle, overlayLegend, overlayMarks } from './svg';
import { measureText } from './plot';

export function heatmapView(
  heat: Heat,
  xLabel: string,
  yLabel: string,
  vLabel: string,
  file: string,
  axes: HeatAxes = {},
): HTMLElement {
  const overlay = axes.overlay ?? null;
  const { cw, ch, left, top, legendH, W, H } = heatmapLayout(heat, xLabel, yLabel, vLabel, measureText, overlay);
  const canvas = h('canvas', {
    width: W,
    height: H,
    class: 'heatmap',
    role: 'img',
    'aria-label': `${vLabel} over ${xLabel} and ${yLabel}`,
  });
  const ctx = canvas.getContext('2d')!;
  ctx.fillStyle = '#fff';
  ctx.fillRect(0, 0, W, H);
  const color = (v: number) =>
    heat.categories ? categoryColor(heat.categories[v], v) : rampColor((v - heat.min) / (heat.max - heat.min || 1));
  let cells = 0;
  heat.ys.forEach((_, yi) =>
    heat.xs.forEach((__, xi) => {
      const v = heat.values[yi][xi];
      const x = left + xi * cw,
        y = top + (heat.ys.length - 1 - yi) * ch;
      ctx.fillStyle = v === null ? '#d0d7de' : color(v);
      ctx.fillRect(x, y, cw - 1, ch - 1);
      if (v !== null) ++cells;
    }),
  );
  ctx.fillStyle = '#24292f';
  ctx.font = '11px sans-serif';
  ctx.textAlign = 'center';
  heat.xs.forEach((x, i) => ctx.fillText(fmt(x), left + i * cw + cw / 2, top + heat.ys.length * ch + 14));
  ctx.textAlign = 'right';
  heat.ys.forEach((y, i) => ctx.fillText(fmt(y), left - 6, top + (heat.ys.length - 1 - i) * ch + ch / 2 + 4));
  ctx.font = '12px sans-serif';
  ctx.textAlign = 'center';
  ctx.fillText(xLabel, left + (cw * heat.xs.length) / 2, top + heat.ys.length * ch + 34);
  ctx.save();
  ctx.translate(12, top + (heat.ys.length * ch) / 2);
  ctx.rotate(-Math.PI / 2);
  ctx.fillText(yLabel, 0, 0);
  ctx.restore();
  // The legend at 11 px, as the layout measured it (and as the SVG writes it).
  ctx.font = '11px sans-serif';
  ctx.textAlign = 'left';
  const ly = H - legendH + 8;
  if (heat.categories) {
    let x = left;
    heat.categories.forEach((c, i) => {
      ctx.fillStyle = categoryColor(c, i);
      ctx.fillRect(x, ly, 14, 14);
      ctx.fillStyle = '#24292f';
      ctx.fillText(c, x + 18, ly + 11);
      x += ctx.measureText(c).width + 36;
    });
  } else {
    for (let i = 0; i < 100; ++i) {
      ctx.fillStyle = rampColor(i / 99);
      ctx.fillRect(left + 60 + i * 2, ly, 2, 14);
    }
    ctx.fillStyle = '#24292f';
    ctx.textAlign = 'right';
    ctx.fillText(fmt(heat.min), left + 54, ly + 11);
    ctx.textAlign = 'left';
    ctx.fillText(`${fmt(heat.max)}  ${vLabel}`, left + 268, ly + 11);
  }
  // A design search's evaluations and answer over the same axes.
  const marks = overlayMarks(heat, overlay, cw, ch, left, top);
  const dot = (x: number, y: number, kind: string, shrink = 0) => {
    const st = markStyle(kind);
    ctx.beginPath();
    ctx.arc(x, y, st.r - shrink, 0, 2 * Math.PI);
    ctx.fillStyle = st.fill;
    ctx.fill();
    ctx.lineWidth = shrink ? 1.5 : st.width;
    ctx.strokeStyle = st.stroke;
    ctx.stroke();
  };
  for (const m of marks) dot(m.x, m.y, m.kind);
  if (overlay) {
    dot(left + 7, ly + 27, 'answer', 2);
    ctx.fillStyle = '#24292f';
    ctx.textAlign = 'left';
    ctx.fillText(overlayLegend(overlay), left + 24, ly + 31);
    // where the legend ends, for the browser tests (the canvas must hold it)
    canvas.dataset.legendRight = String(Math.ceil(left + 24 + ctx.measureText(overlayLegend(overlay)).width));
  }
  const rows: Cell[][] = [];
  heat.ys.forEach((y, yi) =>
    heat.xs.forEach((x, xi) => {
      const v = heat.values[yi][xi];
      rows.push([x, y, v === null ? null : heat.categories ? heat.categories[v] : v]);
    }),
  );
  const fig = h(
    'figure',
    { class: 'plot', 'data-cells': cells, 'data-marks': marks.length, 'data-title': `${vLabel} heatmap` },
    h('figcaption', {}, h('strong', {}, `${vLabel}`), ` over ${xLabel} × ${yLabel}`),
    canvas,
    h(
      'div',
      { class: 'plot-tools' },
      h('button', { type: 'button', onclick: () => download(`${file}.png`, canvas.toDataURL('image/png')) }, 'PNG'),
      h(
        'button',
        {
          type: 'button',
          onclick: () =>
            downloadText(
              `${file}.svg`,
              heatmapSvg(heat, xLabel, yLabel, vLabel, color, measureText, axes),
              'image/svg+xml',
            ),
        },
        'SVG',
      ),
      h(
        'button',
        { type: 'button', onclick: () => downloadText(`${file}.csv`, toCsv([xLabel, yLabel, vLabel], rows)) },
        'CSV',
      ),
    ),
  );
  return fig;
}

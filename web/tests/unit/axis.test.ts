import { describe, expect, it } from 'vitest';
import { decimalsFor, logTicks, niceTicks, tickLabels } from '../../src/axis';

// A label read as a number is its tick's value to the label's precision.
const agrees = (ticks: number[], labels: string[]) =>
  ticks.every((t, i) => {
    const d = labels[i].includes('e') ? 0 : (labels[i].split('.')[1] ?? '').length;
    return Math.abs(Number(labels[i]) - t) <= (labels[i].includes('e') ? 1e-12 * Math.abs(t) : 0.5 * 10 ** -d);
  });

describe('ticks', () => {
  it('never labels a 2.5 step 3 (the tension_sweep axis), nor 28.75 as 28.8', () => {
    for (const [lo, hi] of [
      [0, 12.5],
      [28.2, 28.9],
      [0, 0.00012],
      [-3.3e7, 2e7],
      [1e-5, 4e-5],
      [0.0123, 0.0125],
    ]) {
      for (const n of [2, 4, 6, 8]) {
        const t = niceTicks(lo, hi, n);
        const l = tickLabels(t);
        expect(agrees(t, l), `${lo}..${hi} in ${n}: ${l}`).toBe(true);
        expect(l.every((x, i) => Number(x) === t[i] || x.includes('e'))).toBe(true);
      }
    }
    expect(tickLabels(niceTicks(0, 12.5, 5))).toEqual(['0', '5', '10']);
    expect(tickLabels(niceTicks(0, 12.5, 7))).toEqual(['0', '2', '4', '6', '8', '10', '12']);
    expect(tickLabels([28.2, 28.4, 28.6, 28.8])).toEqual(['28.2', '28.4', '28.6', '28.8']);
    expect(tickLabels([0, 0.00002, 0.00004])).toEqual(['0', '2e-5', '4e-5']);
    // a 0.5 mm step on a radius axis: plain decimals, not 1.85e-2
    expect(tickLabels([0.018, 0.0185, 0.019])).toEqual(['0.0180', '0.0185', '0.0190']);
  });
  it('log axes tick at decades, labelled with their values', () => {
    expect(logTicks(0.0003, 20)).toEqual([0.001, 0.01, 0.1, 1, 10]);
    expect(tickLabels([0.001, 0.01, 1, 100], true)).toEqual(['0.001', '0.01', '1', '100']);
    expect(tickLabels([1e-7, 1e6], true)).toEqual(['1e-7', '1e6']);
    expect(logTicks(3, 40)).toEqual([5, 10, 20]);
    // a loss from 8 down to 0.1: not just two decades
    expect(logTicks(0.095, 8.1)).toEqual([0.1, 0.2, 0.5, 1, 2, 5]);
  });
  it('decimals', () => {
    expect([decimalsFor(2.5), decimalsFor(0.25), decimalsFor(5), decimalsFor(0.001)]).toEqual([1, 2, 0, 3]);
  });
});

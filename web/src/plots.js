// Interactive time-series plots (uPlot): one chart per plot of the report, cursors synced,
// the replay time as a line, events as dashed lines, click to move the replay.

import uPlot from 'uplot';
import { el, fmt } from './util.js';

/** Plots with at most this many samples draw a marker at each. */
const SPARSE_POINTS = 64;

const AXIS = {
  stroke: '#3e4c59',
  grid: { stroke: '#e4e7eb', width: 1 },
  ticks: { stroke: '#cbd2d9', width: 1 },
  font: '12px system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif',
  labelFont: '12px system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif',
};

const PREFIXES = { '-9': 'n', '-6': '\u00b5', '-3': 'm', '3': 'k', '6': 'M', '9': 'G' };
const PREFIXABLE = new Set(['m', 'N', 's', 'rad', 'Pa', 'V', 'A', 'W', 'J', 'Hz', 'g']);

// The y axis in SI-prefixed units when the values are small or large (m -> mm), as in the
// static figures: { factor, unit } with displayed value = value * factor.
function axis_scale(plot) {
  const units = [...new Set(plot.series.map((s) => s.unit).filter((u) => u))];
  let top = 0;
  for (const s of plot.series) for (const v of s.values) if (v !== null) top = Math.max(top, Math.abs(v));
  const e3 = top > 0 ? Math.floor(Math.log10(top) / 3) * 3 : 0;
  const head = units.length === 1 ? units[0].split(/[/\u00b7*^ ]/)[0] : '';
  // As in the SVG figures: 0.1 to 9999 read fine as they are, others get a prefix.
  if (units.length === 1 && PREFIXES[e3] && PREFIXABLE.has(head) && !(top >= 0.1 && top < 1e4)) {
    return { factor: 10 ** -e3, unit: PREFIXES[e3] + units[0] };
  }
  return { factor: 1, unit: units.join(', ') };
}

function axis_label(plot, scale) {
  const unit = scale.unit ? ` [${scale.unit}]` : '';
  return `${plot.y_label || ''}${unit}`.trim();
}

// Draws the events as dashed lines with their labels, under the cursor.
function events_hook(events) {
  return (u) => {
    const { ctx } = u;
    const { top, height, left, width } = u.bbox;
    const dpr = devicePixelRatio || 1;
    ctx.save();
    ctx.beginPath();
    ctx.rect(left, top, width, height);
    ctx.clip();
    ctx.strokeStyle = '#9aa5b1';
    ctx.fillStyle = '#616e7c';
    ctx.lineWidth = dpr;
    ctx.setLineDash([4 * dpr, 3 * dpr]);
    ctx.font = `${11 * dpr}px system-ui, sans-serif`;
    let row = 0, last_end = -Infinity;
    for (const e of events) {
      const x = Math.round(u.valToPos(e.t, 'x', true));
      if (x < left || x > left + width) continue;
      ctx.beginPath();
      ctx.moveTo(x, top);
      ctx.lineTo(x, top + height);
      ctx.stroke();
      const w = ctx.measureText(e.label).width;
      row = x < last_end + 6 * dpr ? (row + 1) % 3 : 0;
      const flip = x + 4 * dpr + w > left + width;
      ctx.textAlign = flip ? 'right' : 'left';
      const tx = flip ? x - 4 * dpr : x + 4 * dpr, ty = top + (12 + 13 * row) * dpr;
      // A white halo keeps the label legible over the curves.
      ctx.setLineDash([]);
      ctx.lineWidth = 3 * dpr;
      ctx.strokeStyle = 'rgba(255, 255, 255, 0.9)';
      ctx.lineJoin = 'round';
      ctx.strokeText(e.label, tx, ty);
      ctx.fillText(e.label, tx, ty);
      ctx.strokeStyle = '#9aa5b1';
      ctx.lineWidth = dpr;
      ctx.setLineDash([4 * dpr, 3 * dpr]);
      last_end = Math.max(last_end, flip ? x : x + 4 * dpr + w);
    }
    ctx.restore();
  };
}

function make_chart(plot, data, store, card) {
  const holder = el('div', { class: 'chart' });
  card.append(holder);
  if (!plot.time.length || !plot.series.length) {
    holder.append(el('p', { class: 'empty' }, 'No samples.'));
    return null;
  }
  const scale = axis_scale(plot);
  const opts = {
    width: Math.max(holder.clientWidth, 300),
    height: 250,
    pxAlign: 0,
    scales: { x: { time: false } },
    series: [
      plot.x_label
        ? { label: plot.x_label, value: (u, v) => (v === null || v === undefined ? '\u2013' : Number(v.toPrecision(6)).toString()) }
        : { label: 'time', value: (u, v) => (v === null || v === undefined ? '\u2013' : `${v.toFixed(3)} s`) },
      ...plot.series.map((s) => ({
        label: s.name,
        stroke: s.colour,
        width: 1.6,
        spanGaps: false,
        // Markers on sparse plots (a sweep over frequencies, force bins), where a sample
        // between gaps would otherwise not show; none on dense time series.
        points: { show: plot.time.length <= SPARSE_POINTS, size: 6 },
        value: (u, v) => (scale.factor !== 1 && v !== null && v !== undefined
          ? fmt(v * scale.factor, scale.unit) : fmt(v, s.unit)),
      })),
    ],
    axes: [
      { ...AXIS, label: plot.x_label || 'time [s]', labelSize: 22 },
      {
        ...AXIS, label: axis_label(plot, scale), labelSize: 22, size: 64,
        values: (u, ticks) => ticks.map((v) => Number((v * scale.factor).toPrecision(6)).toString()),
      },
    ],
    // Plots of a run share its time axis; a summary page's plots each have their own x.
    cursor: data.replay === false ? { drag: { x: true, y: false } }
      : { sync: { key: 'tendril-time' }, drag: { x: true, y: false } },
    legend: { live: true },
    hooks: { draw: [events_hook(data.events)] },
  };
  const columns = [plot.time, ...plot.series.map((s) => s.values)];
  const u = new uPlot(opts, columns, holder);
  new ResizeObserver(() => {
    const w = Math.max(holder.clientWidth, 300);
    if (Math.abs(w - u.width) > 1) u.setSize({ width: w, height: 250 });
  }).observe(holder);
  if (data.replay === false) return u;  // no replay: no time line, and a click moves nothing

  // The replay time as a line in the overlay (no redraw of the curves needed).
  const marker = el('div', { class: 'time-marker' });
  u.over.append(marker);
  const place = () => {
    const x = u.valToPos(store.t, 'x');
    const w = u.over.clientWidth;
    marker.style.display = x >= 0 && x <= w ? 'block' : 'none';
    marker.style.left = `${x}px`;
  };
  store.on(place);
  u.hooks.setScale = [place];
  u.hooks.setSize = [place];
  place();

  // A click (not a drag-zoom) moves the replay to that time.
  let down = null;
  u.over.addEventListener('mousedown', (ev) => { down = [ev.clientX, ev.clientY]; });
  u.over.addEventListener('click', (ev) => {
    if (down && Math.hypot(ev.clientX - down[0], ev.clientY - down[1]) > 3) return;
    const rect = u.over.getBoundingClientRect();
    store.pause();
    store.seek(u.posToVal(ev.clientX - rect.left, 'x'));
  });
  return u;
}

/// One card per plot in container; returns [{plot, chart}].
export function create_plots(container, data, store) {
  if (!data.plots.length) {
    container.append(el('p', { class: 'empty' }, 'This run recorded no signals.'));
    return [];
  }
  return data.plots.map((plot) => {
    const card = el('figure', { class: 'plot', 'data-plot': plot.id },
      el('figcaption', {}, plot.title));
    container.append(card);
    return { plot, chart: make_chart(plot, data, store, card) };
  });
}

// Small helpers shared by the report's modules: DOM building, colours, number formatting.

// Robot links in the 3-D view (distinct from the plot palette so links do not read as signals).
export const LINK_COLOURS = ['#2f6fb5', '#1f9e89', '#e0a12f', '#8e5cc2', '#d1495b', '#4c8c2b'];
export const OBSTACLE_COLOUR = '#e07b39';
export const TUBE_COLOUR = '#7d8fa3';
export const CONTACT_COLOUR = '#d7263d';
export const ESTIMATE_COLOUR = '#7b2cbf';
export const TARGET_COLOUR = '#7b2cbf';

/// el('div', {class: 'x', onclick: f}, child, 'text', ...): a DOM element.
export function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v === undefined || v === null || v === false) continue;
    if (k.startsWith('on') && typeof v === 'function') e.addEventListener(k.slice(2), v);
    else if (k === 'style' && typeof v === 'object') {
      for (const [name, value] of Object.entries(v)) e.style.setProperty(name.replace(/[A-Z]/g, (c) => `-${c.toLowerCase()}`), value);
    }
    else e.setAttribute(k, v === true ? '' : String(v));
  }
  for (const c of children.flat()) {
    if (c === undefined || c === null || c === false) continue;
    e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return e;
}

/// An SVG icon from path data in a 24 x 24 box.
export function icon(d) {
  const ns = 'http://www.w3.org/2000/svg';
  const svg = document.createElementNS(ns, 'svg');
  svg.setAttribute('viewBox', '0 0 24 24');
  svg.setAttribute('aria-hidden', 'true');
  const path = document.createElementNS(ns, 'path');
  path.setAttribute('d', d);
  svg.append(path);
  return svg;
}

/// A value with about 4 significant digits, SI unit appended.
export function fmt(v, unit = '') {
  if (v === null || v === undefined || Number.isNaN(v)) return '\u2013';
  const a = Math.abs(v);
  let s;
  if (a !== 0 && (a < 1e-3 || a >= 1e5)) s = v.toExponential(3);
  else s = Number(v.toPrecision(4)).toString();
  return unit ? `${s} ${unit}` : s;
}

/// Index of the last time stamp <= t (0 if t is before the first).
export function frame_at(time, t) {
  let lo = 0, hi = time.length - 1;
  if (hi < 0 || t <= time[0]) return 0;
  if (t >= time[hi]) return hi;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (time[mid] <= t) lo = mid; else hi = mid;
  }
  return lo;
}

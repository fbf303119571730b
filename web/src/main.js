// The report page: reads the run's data from <script id="report-data"> and builds the 3-D
// replay, the replay controls, the interactive plots and the scenario colouring.

import { create_viewer } from './viewer.js';
import { create_store, create_controls } from './replay.js';
import { create_plots } from './plots.js';
import { highlight_yaml } from './scenario.js';
import {
  el, LINK_COLOURS, OBSTACLE_COLOUR, CONTACT_COLOUR, ESTIMATE_COLOUR, TARGET_COLOUR,
} from './util.js';

function legend(data) {
  const item = (swatch, text) => el('li', {}, swatch, el('span', {}, text));
  const sw = (cls, colour) => el('span', { class: `sw ${cls}`, style: { '--c': colour } });
  const items = data.links.map((l, k) => item(sw('tube', LINK_COLOURS[k % LINK_COLOURS.length]), l.name));
  if (data.links.some((l) => l.disk_radius > 0)) items.push(item(sw('disk', '#c5ccd3'), 'disks'));
  const kinds = [...new Set(data.obstacles.map((o) => o.kind))];
  if (kinds.length) items.push(item(sw('obstacle', OBSTACLE_COLOUR), `obstacle (${kinds.join(', ')})`));
  const contacts = data.frames.flatMap((f) => f.contacts || []);
  if (contacts.some((c) => !c.estimated)) items.push(item(sw('dot', CONTACT_COLOUR), 'contact'));
  if (contacts.some((c) => c.estimated)) items.push(item(sw('ring', ESTIMATE_COLOUR), 'estimated contact'));
  if (data.frames.some((f) => f.target)) items.push(item(sw('frame', TARGET_COLOUR), 'master target'));
  items.push(item(sw('line', '#52606d'), 'tip path'));
  items.push(item(sw('grid', '#b8c2cc'), 'grid 10 mm'));
  return el('ul', { class: 'legend' }, items);
}

function main() {
  const data = JSON.parse(document.getElementById('report-data').textContent);
  const store = create_store(data.time);
  const viewer_box = document.getElementById('viewer');

  // A summary page (an experiment's) has no replay panel.
  let viewer = null;
  if (viewer_box && data.frames.length) {
    viewer = create_viewer(viewer_box, data, store);
    viewer_box.append(legend(data));
  } else if (viewer_box) {
    viewer_box.append(el('div', { class: 'viewer-message' }, 'This run recorded no robot shapes.'));
  }
  const controls = document.getElementById('controls');
  if (controls) create_controls(controls, data, store, viewer);
  const plots = create_plots(document.getElementById('plots'), data, store);

  for (const a of document.querySelectorAll('a.seek')) {
    a.addEventListener('click', (ev) => {
      ev.preventDefault();
      store.pause();
      store.seek(Number(a.dataset.t));
      const replay = document.getElementById('replay');
      if (replay) replay.scrollIntoView({ behavior: 'smooth', block: 'nearest' });
    });
  }
  const code = document.getElementById('scenario-text');
  if (code) highlight_yaml(code);

  // For people poking at the page in the console, and for the browser test.
  window.tendrilReport = { data, store, viewer, plots: plots.map((p) => p.chart), ready: true };

  // Play the run once on opening.
  if (viewer_box && data.time.length > 1) setTimeout(() => store.play(), 400);
}

main();

// Replay time: one store that the 3-D view, the plots and the controls follow, and the controls.

import { el, icon, frame_at } from './util.js';

const PLAY = 'M8 5v14l11-7z';
const PAUSE = 'M6 5h4v14H6zM14 5h4v14h-4z';
const RESTART = 'M12 5V1L7 6l5 5V7a5 5 0 1 1-5 5H5a7 7 0 1 0 7-7z';

/// The replay clock over the frames' time stamps: seek, play, pause, speed; listeners get t.
export function create_store(time) {
  const t0 = time.length ? time[0] : 0;
  const t1 = time.length ? time[time.length - 1] : 0;
  let t = t0;
  let playing = false;
  let speed = 1;
  let last = null;
  const listeners = [];
  const notify = () => listeners.forEach((f) => f(t, playing));

  function tick(now) {
    if (!playing) { last = null; return; }
    if (last !== null) {
      t = Math.min(t1, t + ((now - last) / 1000) * speed);
      if (t >= t1) playing = false;
      notify();
    }
    last = now;
    if (playing) requestAnimationFrame(tick);
  }

  return {
    t0, t1,
    get t() { return t; },
    get playing() { return playing; },
    get speed() { return speed; },
    frame: () => frame_at(time, t),
    seek(value) {
      t = Math.min(t1, Math.max(t0, Number(value)));
      notify();
    },
    play() {
      if (playing || t1 <= t0) return;
      if (t >= t1) t = t0;
      playing = true;
      last = null;
      notify();
      requestAnimationFrame(tick);
    },
    pause() { playing = false; notify(); },
    toggle() { if (playing) this.pause(); else this.play(); },
    set_speed(value) { speed = Number(value); notify(); },
    on(f) { listeners.push(f); },
  };
}

/// Play/pause, the time slider with the events marked on it, speed and view buttons.
export function create_controls(container, data, store, viewer) {
  const play = el('button', { class: 'btn play', type: 'button', title: 'Play / pause (space)', 'aria-label': 'play' });
  const restart = el('button', { class: 'btn', type: 'button', title: 'Back to the start', 'aria-label': 'restart' }, icon(RESTART));
  const slider = el('input', {
    type: 'range', class: 'time-slider', min: store.t0, max: store.t1,
    step: 'any', value: store.t0, 'aria-label': 'replay time',
  });
  const ticks = el('div', { class: 'event-ticks' });
  const span = store.t1 - store.t0;
  for (const e of data.events) {
    if (!(span > 0)) break;
    const x = ((e.t - store.t0) / span) * 100;
    if (x < 0 || x > 100) continue;
    ticks.append(el('button', {
      class: 'event-tick', type: 'button', style: { left: `${x}%` }, title: `${e.t.toFixed(3)} s: ${e.label}`,
      onclick: () => store.seek(e.t),
    }));
  }
  const timeline = el('div', { class: 'timeline' }, ticks, slider);
  const clock = el('output', { class: 'clock', 'aria-live': 'off' });
  const speed = el('select', { class: 'speed', title: 'Replay speed', 'aria-label': 'replay speed' },
    ...[0.1, 0.25, 0.5, 1, 2, 4].map((v) => el('option', { value: v, selected: v === 1 }, `${v}\u00d7`)));
  speed.addEventListener('change', () => store.set_speed(speed.value));
  const views = el('div', { class: 'views', role: 'group', 'aria-label': 'camera' },
    ...['iso', 'front', 'side', 'top'].map((name) => el('button', {
      class: 'btn small', type: 'button', disabled: !viewer,
      onclick: () => viewer && viewer.set_view(name),
    }, name)));

  play.addEventListener('click', () => store.toggle());
  restart.addEventListener('click', () => { store.pause(); store.seek(store.t0); });
  slider.addEventListener('input', () => { store.pause(); store.seek(slider.value); });

  const digits = span < 10 ? 3 : 2;
  function update(t, playing) {
    play.replaceChildren(icon(playing ? PAUSE : PLAY));
    play.setAttribute('aria-label', playing ? 'pause' : 'play');
    if (document.activeElement !== slider || playing) slider.value = t;
    const i = store.frame();
    clock.textContent = `t = ${t.toFixed(digits)} s / ${store.t1.toFixed(digits)} s`;
    clock.title = `frame ${i + 1} of ${data.time.length}`;
  }
  store.on(update);
  update(store.t, store.playing);

  container.append(
    el('div', { class: 'transport' }, play, restart),
    timeline,
    el('div', { class: 'readout' }, clock, el('label', { class: 'speed-label' }, 'speed ', speed)),
    views);

  document.addEventListener('keydown', (ev) => {
    const tag = (ev.target && ev.target.tagName) || '';
    if (tag === 'INPUT' || tag === 'SELECT' || tag === 'TEXTAREA') return;
    if (ev.key === ' ') { ev.preventDefault(); store.toggle(); }
    const i = store.frame();
    if (ev.key === 'ArrowRight' && i + 1 < data.time.length) { store.pause(); store.seek(data.time[i + 1]); }
    if (ev.key === 'ArrowLeft' && i > 0) { store.pause(); store.seek(data.time[i - 1]); }
  });
}

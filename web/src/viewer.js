// 3-D replay of a run: the robot as tubes with disks, obstacles (translucent), contacts as
// markers with force arrows, the master target as a frame, the tip and target paths.
// Scene units are the data's: metres, in the world frame W, z up.

import {
  ArrowHelper, BufferGeometry, CatmullRomCurve3, Color, CylinderGeometry, DirectionalLight,
  DoubleSide, Float32BufferAttribute, FrontSide, GridHelper, Group, HemisphereLight, InstancedMesh,
  LatheGeometry, Line, LineBasicMaterial, LineDashedMaterial, Matrix4, Mesh, MeshBasicMaterial,
  MeshStandardMaterial, PerspectiveCamera, PlaneGeometry, Quaternion, Scene, SphereGeometry,
  TubeGeometry, Vector2, Vector3, WebGLRenderer,
} from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { CSS2DObject, CSS2DRenderer } from 'three/addons/renderers/CSS2DRenderer.js';
import { LINK_COLOURS, OBSTACLE_COLOUR, TUBE_COLOUR, CONTACT_COLOUR, ESTIMATE_COLOUR, TARGET_COLOUR, el } from './util.js';

const Z_UP = new Vector3(0, 0, 1);
const Y_UP = new Vector3(0, 1, 0);

function webgl_available() {
  try {
    const canvas = document.createElement('canvas');
    return !!(canvas.getContext('webgl2') || canvas.getContext('webgl'));
  } catch (e) {
    return false;
  }
}

// Bounding box of everything that moves or stands in the scene (planes excluded: unbounded).
function scene_extent(data) {
  const lo = new Vector3(Infinity, Infinity, Infinity);
  const hi = new Vector3(-Infinity, -Infinity, -Infinity);
  const add = (x, y, z, r = 0) => {
    lo.min(new Vector3(x - r, y - r, z - r));
    hi.max(new Vector3(x + r, y + r, z + r));
  };
  add(0, 0, 0);
  for (const frame of data.frames) {
    for (const line of frame.centrelines) {
      for (let i = 0; i < line.length; i += 3) add(line[i], line[i + 1], line[i + 2]);
    }
    if (frame.target) add(frame.target[0], frame.target[1], frame.target[2]);
  }
  for (const o of data.obstacles) {
    const [x, y, z] = o.p;
    if (o.kind === 'sphere') add(x, y, z, o.radius);
    if (o.kind === 'cylinder' || o.kind === 'tube') {
      const r = o.radius + (o.thickness || 0);
      add(x, y, z, r);
      add(x + o.axis[0] * o.length, y + o.axis[1] * o.length, z + o.axis[2] * o.length, r);
    }
  }
  const centre = lo.clone().add(hi).multiplyScalar(0.5);
  const size = Math.max(hi.clone().sub(lo).length(), 1e-3);
  return { lo, hi, centre, size };
}

// A label for a CSS2DObject: the renderer positions the outer element (its inline transform),
// the inner one carries the look and the offset from the anchor point.
function label_element(text, cls) {
  return el('div', { class: 'scene-anchor' }, el('span', { class: `scene-label ${cls}` }, text));
}

function obstacle_mesh(o, extent) {
  const colour = new Color(o.kind === 'tube' ? TUBE_COLOUR : OBSTACLE_COLOUR);
  // Translucent: the robot stays visible behind and inside an obstacle.
  const material = new MeshStandardMaterial({
    color: colour, transparent: true, opacity: o.kind === 'plane' ? 0.14 : 0.2, roughness: 0.7,
    metalness: 0.0, depthWrite: false, side: o.kind === 'plane' ? DoubleSide : FrontSide,
  });
  const wire = new MeshBasicMaterial({ color: colour, wireframe: true, transparent: true, opacity: 0.12, depthWrite: false });
  const axis = new Vector3(...o.axis).normalize();
  const group = new Group();
  group.name = o.name || o.kind;
  let geometry;
  if (o.kind === 'sphere') {
    geometry = new SphereGeometry(o.radius, 48, 32);
    group.position.set(...o.p);
    group.quaternion.setFromUnitVectors(Y_UP, Z_UP);
  } else if (o.kind === 'cylinder') {
    geometry = new CylinderGeometry(o.radius, o.radius, o.length, 48, 1, false);
    group.position.set(...o.p).addScaledVector(axis, o.length / 2);
    group.quaternion.setFromUnitVectors(Y_UP, axis);
  } else if (o.kind === 'tube') {
    const r0 = o.radius, r1 = o.radius + o.thickness, h = o.length;
    const profile = [
      new Vector2(r0, -h / 2), new Vector2(r1, -h / 2), new Vector2(r1, h / 2),
      new Vector2(r0, h / 2), new Vector2(r0, -h / 2),
    ];
    geometry = new LatheGeometry(profile, 64);
    group.position.set(...o.p).addScaledVector(axis, h / 2);
    group.quaternion.setFromUnitVectors(Y_UP, axis);
  } else if (o.kind === 'plane') {
    const s = 1.6 * extent.size;
    geometry = new PlaneGeometry(s, s, 8, 8);
    // Centre the drawn square where the scene's centre projects onto the plane.
    const p = new Vector3(...o.p);
    const c = extent.centre.clone();
    c.addScaledVector(axis, -c.clone().sub(p).dot(axis));
    group.position.copy(c);
    group.quaternion.setFromUnitVectors(Z_UP, axis);
  } else {
    return null;
  }
  group.add(new Mesh(geometry, material));
  group.add(new Mesh(geometry, wire));
  return group;
}

// An RGB frame (x red, y green, z blue) drawn with cylinders, for the master target.
function frame_marker(length, radius) {
  const group = new Group();
  const axes = [
    [new Vector3(1, 0, 0), 0xd64545],
    [new Vector3(0, 1, 0), 0x3f9142],
    [new Vector3(0, 0, 1), 0x2f6fb5],
  ];
  for (const [dir, colour] of axes) {
    const shaft = new Mesh(
      new CylinderGeometry(radius, radius, length, 12),
      new MeshStandardMaterial({ color: colour, roughness: 0.4 }));
    shaft.quaternion.setFromUnitVectors(Y_UP, dir);
    shaft.position.copy(dir).multiplyScalar(length / 2);
    group.add(shaft);
    const head = new Mesh(
      new CylinderGeometry(0, radius * 2.4, length * 0.28, 16),
      new MeshStandardMaterial({ color: colour, roughness: 0.4 }));
    head.quaternion.setFromUnitVectors(Y_UP, dir);
    head.position.copy(dir).multiplyScalar(length);
    group.add(head);
  }
  const ghost = new Mesh(
    new SphereGeometry(radius * 3.2, 24, 16),
    new MeshStandardMaterial({ color: TARGET_COLOUR, transparent: true, opacity: 0.45, depthWrite: false }));
  group.add(ghost);
  return group;
}

function polyline(points, material) {
  const geometry = new BufferGeometry();
  geometry.setAttribute('position', new Float32BufferAttribute(points, 3));
  const line = new Line(geometry, material);
  if (material.isLineDashedMaterial) line.computeLineDistances();
  return line;
}

export function create_viewer(container, data, store) {
  if (!webgl_available()) {
    container.append(el('div', { class: 'viewer-message' },
      'WebGL is not available in this browser, so the 3-D replay cannot be drawn. ' +
      'The plots, tables and scenario below are complete.'));
    return null;
  }
  const extent = scene_extent(data);
  const s = extent.size;

  const renderer = new WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
  renderer.domElement.className = 'viewer-canvas';
  container.append(renderer.domElement);
  const labels = new CSS2DRenderer();
  labels.domElement.className = 'viewer-labels';
  container.append(labels.domElement);

  const scene = new Scene();
  scene.background = new Color(0xf3f5f8);
  const camera = new PerspectiveCamera(35, 1, s / 1000, s * 100);
  camera.up.copy(Z_UP);
  scene.add(new HemisphereLight(0xffffff, 0x9aa5b1, 1.6));
  const key = new DirectionalLight(0xffffff, 2.2);
  key.position.set(s, -1.5 * s, 2.5 * s);
  scene.add(key);
  const fill = new DirectionalLight(0xffffff, 0.8);
  fill.position.set(-2 * s, s, 0.5 * s);
  scene.add(fill);

  // Ground grid in the base plane z = 0, 10 mm cells.
  const cell = 0.01;
  const cells = Math.max(4, Math.ceil((2 * Math.max(Math.abs(extent.lo.x), Math.abs(extent.hi.x),
    Math.abs(extent.lo.y), Math.abs(extent.hi.y)) + 0.02) / cell / 2) * 2);
  const grid = new GridHelper(cells * cell, cells, 0xc3ccd5, 0xe1e6eb);
  grid.quaternion.setFromUnitVectors(Y_UP, Z_UP);
  scene.add(grid);
  const base_axes = frame_marker(0.008, 0.00035);
  base_axes.children.at(-1).visible = false;
  scene.add(base_axes);

  for (const o of data.obstacles) {
    const mesh = obstacle_mesh(o, extent);
    if (!mesh) continue;
    scene.add(mesh);
    if (o.name) {
      const label = new CSS2DObject(label_element(o.name, 'obstacle'));
      // Local y is the obstacle's axis (world z for a sphere): the label sits under it, out
      // of the way of contact labels, which are mostly on top.
      const bottom = o.kind === 'sphere' ? -1.05 * o.radius : o.kind === 'plane' ? 0 : -0.5 * o.length;
      label.position.set(0, bottom, 0);
      mesh.add(label);
    }
  }

  // Robot links: a tube mesh per link (rebuilt per frame), end caps and disks.
  const links = data.links.map((link, k) => {
    const colour = new Color(LINK_COLOURS[k % LINK_COLOURS.length]);
    const material = new MeshStandardMaterial({ color: colour, roughness: 0.38, metalness: 0.35 });
    const tube = new Mesh(new BufferGeometry(), material);
    scene.add(tube);
    const cap_geometry = new SphereGeometry(link.radius, 20, 12);
    const caps = [new Mesh(cap_geometry, material), new Mesh(cap_geometry, material)];
    caps.forEach((c) => scene.add(c));
    let disks = null;
    const max_disks = Math.max(0, ...data.frames.map((f) => (f.disks ? f.disks[k].length / 7 : 0)));
    if (link.disk_radius > 0 && max_disks > 0) {
      const g = new CylinderGeometry(link.disk_radius, link.disk_radius,
        Math.max(link.disk_thickness, link.radius * 0.4), 32);
      g.rotateX(Math.PI / 2);  // disk normal along local z
      // Disks tinted with their link's colour, so the segments read apart.
      const tint = colour.clone().lerp(new Color(0xffffff), 0.55);
      disks = new InstancedMesh(g, new MeshStandardMaterial({ color: tint, roughness: 0.45, metalness: 0.15 }), max_disks);
      disks.count = 0;
      scene.add(disks);
    }
    return { link, tube, caps, disks };
  });

  // Paths over the whole run: the tip (end of the last link) and the master target.
  const tip_points = [];
  const target_points = [];
  for (const f of data.frames) {
    const last = f.centrelines[f.centrelines.length - 1];
    if (last) tip_points.push(last[last.length - 3], last[last.length - 2], last[last.length - 1]);
    if (f.target) target_points.push(f.target[0], f.target[1], f.target[2]);
  }
  if (tip_points.length >= 6) {
    scene.add(polyline(tip_points, new LineBasicMaterial({ color: 0x52606d, transparent: true, opacity: 0.7 })));
  }
  if (target_points.length >= 6) {
    scene.add(polyline(target_points, new LineDashedMaterial({
      color: TARGET_COLOUR, dashSize: s / 120, gapSize: s / 160,
    })));
  }

  const max_radius = Math.max(...data.links.map((l) => l.radius), s / 400);
  const target = frame_marker(Math.max(4 * max_radius, s / 14), Math.max(max_radius * 0.22, s / 900));
  target.visible = false;
  scene.add(target);
  const target_label = new CSS2DObject(label_element('target', 'target'));
  target_label.position.set(0, 0, max_radius * 3);
  target.add(target_label);

  // Contact markers: a pool grown on demand.
  let f_max = 0;
  for (const f of data.frames) {
    for (const c of f.contacts || []) {
      if (c.f) f_max = Math.max(f_max, Math.hypot(...c.f));
    }
  }
  const force_scale = f_max > 0 ? (0.22 * s) / f_max : 0;
  const marker_geometry = new SphereGeometry(max_radius * 1.25, 20, 14);
  const measured_material = new MeshStandardMaterial({ color: CONTACT_COLOUR, roughness: 0.3, emissive: 0x3a0008 });
  const estimate_material = new MeshBasicMaterial({ color: ESTIMATE_COLOUR, wireframe: true });
  const markers = [];
  function marker(i) {
    while (markers.length <= i) {
      const mesh = new Mesh(marker_geometry, measured_material);
      const arrow = new ArrowHelper(new Vector3(0, 0, 1), new Vector3(), 1, CONTACT_COLOUR);
      const label = new CSS2DObject(label_element('', 'contact'));
      mesh.add(label);
      scene.add(mesh);
      scene.add(arrow);
      markers.push({ mesh, arrow, label });
    }
    return markers[i];
  }

  const controls = new OrbitControls(camera, renderer.domElement);
  controls.enableDamping = true;
  controls.dampingFactor = 0.12;
  controls.screenSpacePanning = true;

  const views = {
    iso: new Vector3(1.0, -1.35, 0.85),
    front: new Vector3(0, -1, 0.02),
    side: new Vector3(1, 0, 0.02),
    top: new Vector3(0.001, -0.02, 1),
  };
  function set_view(name) {
    const dir = views[name].clone().normalize();
    // The box's half-diagonal overstates what must fit: 0.92 of it frames the robot snugly.
    const radius = 0.46 * s;
    const fov = (Math.min(camera.fov, camera.fov * camera.aspect) * Math.PI) / 360;
    const distance = radius / Math.tan(fov);
    controls.target.copy(extent.centre);
    camera.position.copy(extent.centre).addScaledVector(dir, distance);
    camera.lookAt(extent.centre);
    controls.update();
    dirty = true;
  }

  const m = new Matrix4();
  const q = new Quaternion();
  const v = new Vector3();
  const one = new Vector3(1, 1, 1);
  let shown = -1;
  let dirty = true;

  function show_frame(i) {
    if (i === shown) return;
    shown = i;
    const f = data.frames[i];
    links.forEach((L, k) => {
      const flat = f.centrelines[k];
      const pts = [];
      for (let j = 0; j < flat.length; j += 3) pts.push(new Vector3(flat[j], flat[j + 1], flat[j + 2]));
      let length = 0;
      for (let j = 1; j < pts.length; ++j) length += pts[j].distanceTo(pts[j - 1]);
      L.tube.geometry.dispose();
      if (length > 1e-9) {
        const curve = new CatmullRomCurve3(pts, false, 'centripetal');
        L.tube.geometry = new TubeGeometry(curve, Math.max(24, pts.length * 3), L.link.radius, 16, false);
        L.tube.visible = true;
      } else {
        L.tube.geometry = new BufferGeometry();
        L.tube.visible = false;
      }
      L.caps[0].position.copy(pts[0]);
      L.caps[1].position.copy(pts[pts.length - 1]);
      if (L.disks) {
        const d = f.disks ? f.disks[k] : [];
        const n = d.length / 7;
        for (let j = 0; j < n; ++j) {
          v.set(d[7 * j], d[7 * j + 1], d[7 * j + 2]);
          q.set(d[7 * j + 3], d[7 * j + 4], d[7 * j + 5], d[7 * j + 6]);
          m.compose(v, q, one);
          L.disks.setMatrixAt(j, m);
        }
        L.disks.count = n;
        L.disks.instanceMatrix.needsUpdate = true;
      }
    });
    if (f.target) {
      target.visible = true;
      target.position.set(f.target[0], f.target[1], f.target[2]);
      target.quaternion.set(f.target[3], f.target[4], f.target[5], f.target[6]);
    } else {
      target.visible = false;
    }
    const contacts = f.contacts || [];
    contacts.forEach((c, j) => {
      const mk = marker(j);
      mk.mesh.visible = true;
      mk.mesh.material = c.estimated ? estimate_material : measured_material;
      mk.mesh.position.set(...c.p);
      const text = mk.label.element.firstChild;
      text.textContent = c.label;
      text.classList.toggle('estimated', !!c.estimated);
      mk.label.visible = true;
      const fl = c.f ? Math.hypot(...c.f) : 0;
      if (fl > 0 && force_scale > 0) {
        mk.arrow.visible = true;
        mk.arrow.position.set(...c.p);
        mk.arrow.setDirection(new Vector3(...c.f).normalize());
        const len = fl * force_scale;
        mk.arrow.setLength(len, Math.min(0.3 * len, s / 30), Math.min(0.15 * len, s / 60));
        mk.arrow.setColor(c.estimated ? ESTIMATE_COLOUR : CONTACT_COLOUR);
      } else {
        mk.arrow.visible = false;
      }
    });
    for (let j = contacts.length; j < markers.length; ++j) {
      markers[j].mesh.visible = false;
      markers[j].arrow.visible = false;
      markers[j].label.visible = false;
    }
    dirty = true;
  }

  function resize() {
    const w = Math.max(container.clientWidth, 10);
    const h = Math.max(container.clientHeight, 10);
    renderer.setSize(w, h, false);
    renderer.domElement.style.width = `${w}px`;
    renderer.domElement.style.height = `${h}px`;
    labels.setSize(w, h);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    dirty = true;
  }
  new ResizeObserver(resize).observe(container);
  resize();
  set_view('iso');
  controls.addEventListener('change', () => { dirty = true; });

  function loop() {
    controls.update();
    show_frame(store.frame());
    if (dirty) {
      renderer.render(scene, camera);
      labels.render(scene, camera);
      dirty = false;
    }
    requestAnimationFrame(loop);
  }
  show_frame(store.frame());
  requestAnimationFrame(loop);

  return {
    set_view,
    canvas: renderer.domElement,
    shown_frame: () => shown,
    /// Renders now (the test reads the canvas after a seek without waiting for a frame).
    render_now() {
      show_frame(store.frame());
      renderer.render(scene, camera);
      labels.render(scene, camera);
    },
  };
}

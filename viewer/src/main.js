// The conformod viewer page: the surface with the conformal checkerboard of its map, the planar image beside it
// (linked hover), corner picking, and (served by `conformod serve`) live recomputation for picked corners.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { boundaryIndex, cornerError, cornerArcs } from './corners.js';

const data = JSON.parse(document.getElementById('conformod-data').textContent);
const $ = (id) => document.getElementById(id);

function decode(b64, Type) {
  const bin = atob(b64), bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
  return new Type(bytes.buffer);
}

const mesh = data.mesh;
const nV = mesh.vertices;
const positions = decode(mesh.positions, Float32Array);
const inputIds = decode(mesh.input_ids, Int32Array);
const faces = decode(mesh.display_faces, Uint32Array);
const boundary = boundaryIndex(mesh.loops.map((l) => Array.from(decode(l, Int32Array))), nV);
let result = null;  // the current results (data.result, then the server's answers)
let uv = null;      // Float32Array 2 * nV

// ---- colours and the checkerboard shader ------------------------------------------------------------------
const roleColours = { outer: 0xe0a020, inner: 0x20b0c0, concentric: 0x20b0c0, axis: 0xd04090, free: 0x60c040,
                      boundary: 0xe0a020 };
const sideColours = [0xd03030, 0x3070e0, 0xd03030, 0x3070e0];  // p1->p2 and p3->p4 (f1 = 0, 1); p2->p3, p4->p1
const cornerColours = ['#ff5050', '#50a0ff', '#ffd040', '#60e060'];
const CHECKER_A = new THREE.Color(0xf0ede4), CHECKER_B = new THREE.Color(0x3a6ea5);

const vertexShader = `
attribute vec2 mapUv;
varying vec2 vUv;
varying vec3 vNormal;
varying vec3 vView;
void main() {
  vUv = mapUv;
  vNormal = normalize(normalMatrix * normal);
  vec4 mv = modelViewMatrix * vec4(position, 1.0);
  vView = -mv.xyz;
  gl_Position = projectionMatrix * mv;
}`;
const fragmentShader = `
uniform int mode;        // 0 rectangle / circle domain: cartesian squares; 1 annulus: squares in (log r, angle);
                         // 2 period matrix: no map, a plain surface
uniform float cells;     // squares per unit of the checker coordinates
uniform float lit;       // 1 on the surface (shaded), 0 on the flat image
uniform vec3 colourA;
uniform vec3 colourB;
varying vec2 vUv;
varying vec3 vNormal;
varying vec3 vView;
void main() {
  if (mode == 2) {
    float plain = lit > 0.5 ? 0.45 + 0.55 * abs(dot(normalize(vNormal), normalize(vView))) : 1.0;
    gl_FragColor = vec4(colourA * plain, 1.0);
    return;
  }
  vec2 q = mode == 1 ? vec2(log(max(length(vUv), 1e-12)), atan(vUv.y, vUv.x)) * cells : vUv * cells;
  float checker = mod(floor(q.x) + floor(q.y), 2.0);
  vec3 colour = mix(colourA, colourB, checker);
  vec2 w = fwidth(q);
  if (mode == 1) {  // the angle's derivative from d(atan) = (x dy - y dx) / r^2: no spike where atan jumps
    vec2 dx = dFdx(vUv), dy = dFdy(vUv);
    float r2 = max(dot(vUv, vUv), 1e-24);
    w.y = cells * (abs(vUv.x * dx.y - vUv.y * dx.x) + abs(vUv.x * dy.y - vUv.y * dy.x)) / r2;
  }
  vec2 d = abs(fract(q + 0.5) - 0.5) / max(w, 1e-6);  // distance to the iso-lines (integer q) in pixels
  float iso = 1.0 - clamp(min(d.x, d.y) - 0.3, 0.0, 1.0);
  colour = mix(colour, vec3(0.1), 0.8 * iso * step(max(w.x, w.y), 0.5));
  if (lit > 0.5) {
    vec3 n = normalize(vNormal);
    float shade = 0.45 + 0.55 * abs(dot(n, normalize(vView)));
    colour *= shade;
  }
  gl_FragColor = vec4(colour, 1.0);
}`;

function checkerMaterial(litSurface) {
  return new THREE.ShaderMaterial({
    vertexShader, fragmentShader, side: THREE.DoubleSide,
    uniforms: { mode: { value: 0 }, cells: { value: 8 }, lit: { value: litSurface ? 1 : 0 },
                colourA: { value: CHECKER_A }, colourB: { value: CHECKER_B } },
    extensions: { derivatives: true },
  });
}

// ---- two views --------------------------------------------------------------------------------------------
function makeView(container, camera) {
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setClearColor(0x202428);
  container.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  const view = { container, renderer, scene, camera, controls: new OrbitControls(camera, renderer.domElement) };
  view.render = () => renderer.render(scene, camera);
  view.controls.addEventListener('change', () => requestRender());
  return view;
}

const surfaceView = makeView($('surface'), new THREE.PerspectiveCamera(35, 1, 1e-3, 1e3));
const planeView = makeView($('plane'), new THREE.OrthographicCamera(-1, 1, 1, -1, -10, 10));
planeView.controls.enableRotate = false;
planeView.controls.screenSpacePanning = true;
planeView.controls.mouseButtons = { LEFT: THREE.MOUSE.PAN, MIDDLE: THREE.MOUSE.DOLLY, RIGHT: THREE.MOUSE.PAN };

let renderQueued = false;
function requestRender() {
  if (renderQueued) return;
  renderQueued = true;
  requestAnimationFrame(() => { renderQueued = false; surfaceView.render(); planeView.render(); });
}

// Surface geometry: all vertices (exact positions and ids), display faces (all of them, or clustered).
const surfaceGeometry = new THREE.BufferGeometry();
surfaceGeometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
surfaceGeometry.setIndex(new THREE.BufferAttribute(faces, 1));
surfaceGeometry.computeVertexNormals();
surfaceGeometry.computeBoundingSphere();
const uvAttribute = new THREE.BufferAttribute(new Float32Array(2 * nV), 2);
surfaceGeometry.setAttribute('mapUv', uvAttribute);
const surfaceMesh = new THREE.Mesh(surfaceGeometry, checkerMaterial(true));
surfaceView.scene.add(surfaceMesh);

const planePositions = new THREE.BufferAttribute(new Float32Array(3 * nV), 3);
const planeGeometry = new THREE.BufferGeometry();
planeGeometry.setAttribute('position', planePositions);
planeGeometry.setAttribute('normal', new THREE.BufferAttribute(new Float32Array(3 * nV), 3));
planeGeometry.setAttribute('mapUv', uvAttribute);
planeGeometry.setIndex(new THREE.BufferAttribute(faces, 1));
const planeMesh = new THREE.Mesh(planeGeometry, checkerMaterial(false));
planeView.scene.add(planeMesh);

const { center, radius } = surfaceGeometry.boundingSphere;
surfaceView.camera.up.set(0, 0, 1);
surfaceView.camera.near = radius * 0.01;
surfaceView.camera.far = radius * 20;
function fitSurfaceCamera() {  // the bounding sphere inside the narrower of the two fields of view
  const cam = surfaceView.camera, half = Math.tan((cam.fov * Math.PI) / 360);
  const distance = (radius * 1.08) / Math.sin(Math.atan(half * Math.min(1, cam.aspect)));
  cam.position.copy(center).add(new THREE.Vector3(0.35, -1.1, 1.5).normalize().multiplyScalar(distance));
  surfaceView.controls.target.copy(center);
  surfaceView.controls.update();
}

// ---- overlays: boundary loops by role, corner markers and labels, hover markers -----------------------------
const overlays = { surface: new THREE.Group(), plane: new THREE.Group() };
surfaceView.scene.add(overlays.surface);
planeView.scene.add(overlays.plane);

function polyline(vertices, colour, coords, dims, closed) {
  const pts = new Float32Array(3 * (vertices.length + (closed ? 1 : 0)));
  const list = closed ? [...vertices, vertices[0]] : vertices;
  list.forEach((v, i) => { for (let k = 0; k < dims; ++k) pts[3 * i + k] = coords[dims * v + k]; });
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(pts, 3));
  const line = new THREE.Line(g, new THREE.LineBasicMaterial({ color: colour, depthTest: dims === 3 }));
  line.renderOrder = 2;
  return line;
}

/// Mesh edges as vertex pairs (a 1-chain, e.g. a homology cycle) drawn on the surface.
function segments(pairs, colour) {
  const pts = new Float32Array(3 * pairs.length);
  pairs.forEach((v, i) => { for (let k = 0; k < 3; ++k) pts[3 * i + k] = positions[3 * v + k]; });
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(pts, 3));
  const lines = new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color: colour }));
  lines.renderOrder = 2;
  return lines;
}

function label(text, colour, scale) {
  const canvas = document.createElement('canvas');
  canvas.width = 64; canvas.height = 32;
  const ctx = canvas.getContext('2d');
  ctx.fillStyle = 'rgba(0,0,0,0.65)';
  ctx.fillRect(0, 0, 64, 32);
  ctx.font = 'bold 22px sans-serif';
  ctx.fillStyle = colour;
  ctx.textAlign = 'center';
  ctx.textBaseline = 'middle';
  ctx.fillText(text, 32, 17);
  const sprite = new THREE.Sprite(new THREE.SpriteMaterial({ map: new THREE.CanvasTexture(canvas), depthTest: false, sizeAttenuation: false }));
  sprite.scale.set(2 * scale, scale, 1);
  sprite.center.set(-0.15, -0.2);
  sprite.renderOrder = 3;
  return sprite;
}

function dot(colour, size) {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3), 3));
  const p = new THREE.Points(g, new THREE.PointsMaterial({ color: colour, size, sizeAttenuation: false, depthTest: false }));
  p.renderOrder = 4;
  return p;
}

const vertex3 = (v) => new THREE.Vector3(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]);
const vertex2 = (v) => new THREE.Vector3(uv[2 * v], uv[2 * v + 1], 0);

function drawOverlays(corners) {
  for (const g of Object.values(overlays)) g.clear();
  const shownCorners = corners && !cornerError(corners, boundary, inputIds, result.method) ? corners : null;
  boundary.loops.forEach((loop, l) => {
    if (result.method === 'quadrilateral' && shownCorners) return;
    const colour = roleColours[result.loop_roles[l]] ?? roleColours.boundary;
    overlays.surface.add(polyline(loop, colour, positions, 3, true));
    overlays.plane.add(polyline(loop, colour, uv, 2, true));
  });
  for (const c of result.homology_cycles || []) overlays.surface.add(segments(decode(c.edges, Int32Array), c.colour));
  if (result.method === 'quadrilateral' && shownCorners) {
    cornerArcs(shownCorners, boundary).forEach((arc, k) => {
      overlays.surface.add(polyline(arc, sideColours[k], positions, 3, false));
      overlays.plane.add(polyline(arc, sideColours[k], uv, 2, false));
    });
  }
  (corners || []).forEach((c, k) => {
    for (const [group, at] of [[overlays.surface, vertex3(c)], [overlays.plane, vertex2(c)]]) {
      const l = label(`p${k + 1}`, cornerColours[k], group === overlays.surface ? 0.025 : planeExtent * 0.04);
      l.position.copy(at);
      group.add(l);
      const d = dot(cornerColours[k], 9);
      d.position.copy(at);
      group.add(d);
    }
  });
  requestRender();
}

const hoverMarks = { surface: dot(0xff2060, 10), plane: dot(0xff2060, 10) };
surfaceView.scene.add(hoverMarks.surface);
planeView.scene.add(hoverMarks.plane);
hoverMarks.surface.visible = hoverMarks.plane.visible = false;

// ---- results --------------------------------------------------------------------------------------------------
let planeExtent = 1;  // the larger side of the image's bounding box
function fitPlaneCamera() {
  let lo = [Infinity, Infinity], hi = [-Infinity, -Infinity];
  for (let v = 0; v < nV; ++v)
    for (let k = 0; k < 2; ++k) { lo[k] = Math.min(lo[k], uv[2 * v + k]); hi[k] = Math.max(hi[k], uv[2 * v + k]); }
  const cam = planeView.camera, el = planeView.container;
  const aspect = el.clientWidth / Math.max(1, el.clientHeight);
  planeExtent = Math.max(hi[0] - lo[0], hi[1] - lo[1]);
  const cx = (lo[0] + hi[0]) / 2, cy = (lo[1] + hi[1]) / 2;
  let w = (hi[0] - lo[0]) * 1.15, h = (hi[1] - lo[1]) * 1.15;
  if (!(w > 0 && h > 0)) w = h = 1;  // no planar image (a period matrix)
  if (w / h < aspect) w = h * aspect; else h = w / aspect;
  Object.assign(cam, { left: -w / 2, right: w / 2, top: h / 2, bottom: -h / 2, zoom: 1 });
  cam.position.set(cx, cy, 5);
  planeView.controls.target.set(cx, cy, 0);
  cam.updateProjectionMatrix();
  planeView.controls.update();
}

function fmt(x, digits = 12) { return x === null || x === undefined ? '-' : Number(x).toPrecision(digits); }

function showResult(r) {
  result = r;
  uv = decode(r.uv, Float32Array);
  uvAttribute.array.set(uv);
  uvAttribute.needsUpdate = true;
  for (let v = 0; v < nV; ++v) { planePositions.array[3 * v] = uv[2 * v]; planePositions.array[3 * v + 1] = uv[2 * v + 1]; }
  planePositions.needsUpdate = true;
  planeGeometry.computeBoundingSphere();
  planeGeometry.computeBoundingBox();
  const annulus = r.method === 'annulus', periodMatrix = r.method === 'period_matrix';
  for (const m of [surfaceMesh.material, planeMesh.material]) {
    m.uniforms.mode.value = periodMatrix ? 2 : annulus ? 1 : 0;
    // Rectangle [0,1] x [0,h]: 8 squares across; annulus: 16 around; circle domain (unit disk): 5 per unit.
    m.uniforms.cells.value = annulus ? 16 / (2 * Math.PI) : r.method === 'quadrilateral' ? 8 : 5;
  }
  const lines = [`method   ${r.method}`];
  if (periodMatrix) {
    periodMatrixLines(r, lines);
  } else {
    resultLines(r, lines);
  }
  lines.push(`solve    ${fmt(r.solve_s, 3)} s`);
  $('result').textContent = lines.join('\n');
  const roles = [...new Set(r.loop_roles)];
  const legend = r.method === 'quadrilateral'
    ? [['p1-p2, p3-p4 (h-sides: f1 = 0, 1)', sideColours[0]], ['p2-p3, p4-p1', sideColours[1]]]
    : roles.map((role) => [`${role} loop`, roleColours[role] ?? roleColours.boundary]);
  for (const c of r.homology_cycles || []) legend.push([`cycle ${c.name}`, c.colour]);
  $('legend').replaceChildren(...legend.map(([text, colour]) => {
    const item = document.createElement('div');
    item.innerHTML = `<span class="swatch" style="background:#${colour.toString(16).padStart(6, '0')}"></span>`;
    item.append(text);
    return item;
  }));
  $('warnings').replaceChildren(...r.warnings.map((w) => Object.assign(document.createElement('li'), { textContent: w })));
  $('plane-caption').textContent = { quadrilateral: `planar image: rectangle [0,1] x [0,h], h = ${fmt(r.module, 8)}`,
                                     annulus: `planar image: annulus r < |z| < 1, r = ${fmt(r.module, 8)}`,
                                     circle_domain: 'planar image: circle domain (outer loop = unit circle)',
                                     period_matrix: 'no planar image: a period matrix (see the result)' }[r.method];
  fitPlaneCamera();
  drawOverlays(picks.length ? picks : r.corner_vertices || null);
}

/// The result panel of a quadrilateral, annulus or circle domain: module, bracket or estimates, circles.
function resultLines(r, lines) {
  const name = { quadrilateral: 'h', annulus: 'r', circle_domain: 'r1' }[r.method];
  lines.push(`module   ${name} = ${fmt(r.module)}`);
  if (r.bounds) {
    lines.push(`bracket  [${fmt(r.bounds[0])}, ${fmt(r.bounds[1])}]`);
    lines.push(`         relative width ${fmt((r.bounds[1] - r.bounds[0]) / r.module, 3)} (rigorous for the PL surface)`);
  } else {
    lines.push(r.uncertainty ? 'bracket  none for circle domains; each invariant ± its error estimate (Richardson)'
                             : 'bracket  none for circle domains (error estimate skipped)');
  }
  if (r.corners) lines.push(`corners  ${r.corners.join(',')}`);
  if (r.method === 'circle_domain') {
    const pm = (x, i) => (r.uncertainty ? `${fmt(x, 8)} ± ${fmt(r.uncertainty[i], 2)}` : fmt(x, 8));
    lines.push(`invariants ${r.invariants.map(pm).join('  ')}`);
    for (const c of r.circles)
      lines.push(`  ${c.role.padEnd(10)} loop ${c.loop.min_vertex}: centre (${fmt(c.center[0], 6)}, ${fmt(c.center[1], 6)}) radius ${fmt(c.radius, 6)} hyperbolic length ${fmt(c.hyperbolic_length, 8)}`);
  }
}

/// The result panel of a period matrix: the class, the reduced Ω, the energy spectrum with its rigorous brackets,
/// the boundary geodesics when computed, and where the homology basis is drawn.
function periodMatrixLines(r, lines) {
  const pm = r.period_matrix, g = pm.genus;
  lines.push(`class    ${r.class_key}${r.double ? ` (Schottky double of genus ${r.double.genus})` : ''}`);
  lines.push(`reduced Omega (genus ${g}; Siegel-reduced, its Sp(2g, Z) transform in the JSON)`);
  for (let i = 0; i < g; ++i)
    lines.push('  ' + pm.reduced.re[i].map((x, k) => `${fmt(x, 6)}${pm.reduced.im[i][k] < 0 ? '-' : '+'}${fmt(Math.abs(pm.reduced.im[i][k]), 6)}i`).join('  '));
  lines.push('energy spectrum (basis-free; rigorous brackets for the PL surface)');
  r.energy_spectrum.forEach((e, k) => lines.push(`  E${k + 1} = ${fmt(e.energy, 10)}  [${fmt(e.bounds[0], 10)}, ${fmt(e.bounds[1], 10)}]`));
  for (const l of r.hyperbolic_lengths || [])
    lines.push(`  loop ${l.min_vertex}: hyperbolic length ${fmt(l.length, 8)} ± ${fmt(l.uncertainty, 2)}`);
  lines.push(r.homology_cycles.length ? `homology basis: ${r.homology_cycles.map((c) => c.name).join(', ')} drawn (a_i . b_j = delta_ij)`
                                      : 'homology basis: on the Schottky double (not drawn on the surface)');
}

// ---- picking: hover (linked) and corners ----------------------------------------------------------------------
const raycaster = new THREE.Raycaster();
const pointer = new THREE.Vector2();

function hit(view, object, event) {
  const rect = view.renderer.domElement.getBoundingClientRect();
  pointer.set(((event.clientX - rect.left) / rect.width) * 2 - 1, -((event.clientY - rect.top) / rect.height) * 2 + 1);
  raycaster.setFromCamera(pointer, view.camera);
  const hits = raycaster.intersectObject(object, false);
  return hits.length ? hits[0] : null;
}

/// Nearest vertex to a point (3D) among all vertices: a hashed uniform grid (typed arrays), built on first use.
let grid = null;
function buildGrid() {
  const cell = Math.max((2 * radius) / Math.sqrt(nV), 1e-12), size = 1 << Math.min(22, Math.ceil(Math.log2(2 * nV)));
  const hashOf = (x, y, z) => (Math.imul(x, 73856093) ^ Math.imul(y, 19349663) ^ Math.imul(z, 83492791)) & (size - 1);
  const hashes = new Int32Array(nV), start = new Int32Array(size + 1), items = new Int32Array(nV);
  for (let v = 0; v < nV; ++v) {
    hashes[v] = hashOf(Math.floor(positions[3 * v] / cell), Math.floor(positions[3 * v + 1] / cell), Math.floor(positions[3 * v + 2] / cell));
    ++start[hashes[v] + 1];
  }
  for (let h = 0; h < size; ++h) start[h + 1] += start[h];
  const fill = start.slice(0, size);
  for (let v = 0; v < nV; ++v) items[fill[hashes[v]]++] = v;
  return { cell, hashOf, start, items };
}
function nearestVertex(p) {
  grid ??= buildGrid();
  const c = [p.x, p.y, p.z].map((x) => Math.floor(x / grid.cell));
  let best = -1, bestD = Infinity;
  for (let r = 1; r <= 64 && (best < 0 || r <= 2); ++r) {  // ring 1, then one ring more once a candidate is found
    for (let dx = -r; dx <= r; ++dx) for (let dy = -r; dy <= r; ++dy) for (let dz = -r; dz <= r; ++dz) {
      const h = grid.hashOf(c[0] + dx, c[1] + dy, c[2] + dz);
      for (let i = grid.start[h]; i < grid.start[h + 1]; ++i) {
        const v = grid.items[i];
        const d = (positions[3 * v] - p.x) ** 2 + (positions[3 * v + 1] - p.y) ** 2 + (positions[3 * v + 2] - p.z) ** 2;
        if (d < bestD) { bestD = d; best = v; }
      }
    }
  }
  return best;
}

/// The surface point and map point of a hit (barycentric interpolation on the hit face) and its nearest vertex.
function locate(h, onPlane) {
  const f = h.faceIndex, a = faces[3 * f], b = faces[3 * f + 1], c = faces[3 * f + 2];
  const tri = onPlane ? [vertex2(a), vertex2(b), vertex2(c)] : [vertex3(a), vertex3(b), vertex3(c)];
  const bary = new THREE.Vector3();
  THREE.Triangle.getBarycoord(h.point, tri[0], tri[1], tri[2], bary);
  const mix = (get) => get(a).multiplyScalar(bary.x).add(get(b).multiplyScalar(bary.y)).add(get(c).multiplyScalar(bary.z));
  const point3 = onPlane ? mix(vertex3) : h.point.clone();
  const point2 = mix(vertex2);
  let vertex;
  if (!mesh.decimated) vertex = [a, b, c][[bary.x, bary.y, bary.z].indexOf(Math.max(bary.x, bary.y, bary.z))];
  else vertex = nearestVertex(point3);
  return { point3, point2, vertex };
}

function showHover(loc) {
  if (!loc) {
    hoverMarks.surface.visible = hoverMarks.plane.visible = false;
    $('hover').textContent = '-';
    requestRender();
    return;
  }
  hoverMarks.surface.position.copy(loc.point3);
  hoverMarks.plane.position.copy(loc.point2);
  hoverMarks.surface.visible = hoverMarks.plane.visible = true;
  const v = loc.vertex, p = vertex3(v);
  $('hover').textContent = `vertex ${inputIds[v]}${boundary.loopOf[v] >= 0 ? ' (boundary)' : ''}\n` +
    `position (${fmt(p.x, 7)}, ${fmt(p.y, 7)}, ${fmt(p.z, 7)})` +
    (result.method === 'period_matrix' ? '' : `\nmap (${fmt(uv[2 * v], 7)}, ${fmt(uv[2 * v + 1], 7)})`);
  requestRender();
}

let hoverEvent = null, lastHoverMs = 0;
function onHover(view, object, onPlane) {
  return (event) => {
    const first = hoverEvent === null;
    hoverEvent = { view, object, onPlane, event };
    if (!first) return;
    requestAnimationFrame(() => {
      const e = hoverEvent;
      hoverEvent = null;
      const t0 = performance.now();
      const h = hit(e.view, e.object, e.event);
      showHover(h ? locate(h, e.onPlane) : null);
      lastHoverMs = performance.now() - t0;
    });
  };
}
surfaceView.renderer.domElement.addEventListener('pointermove', onHover(surfaceView, surfaceMesh, false));
planeView.renderer.domElement.addEventListener('pointermove', onHover(planeView, planeMesh, true));

const picks = [];  // internal ids
let down = null;

function nearestBoundaryVertex(p) {
  let best = -1, bestD = Infinity;
  for (const loop of boundary.loops)
    for (const v of loop) {
      const d = vertex3(v).distanceToSquared(p);
      if (d < bestD) { bestD = d; best = v; }
    }
  return best;
}

/// A click just off the drawn surface (e.g. beside a clustered display mesh): the boundary vertex nearest to it on
/// screen, within maxPixels, or -1.
function boundaryVertexOnScreen(event, maxPixels) {
  const rect = surfaceView.renderer.domElement.getBoundingClientRect();
  let best = -1, bestD = maxPixels * maxPixels;
  const q = new THREE.Vector3();
  for (const loop of boundary.loops)
    for (const v of loop) {
      q.set(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]).project(surfaceView.camera);
      const dx = rect.left + ((q.x + 1) / 2) * rect.width - event.clientX, dy = rect.top + ((1 - q.y) / 2) * rect.height - event.clientY;
      if (dx * dx + dy * dy < bestD) { bestD = dx * dx + dy * dy; best = v; }
    }
  return best;
}

function setMessage(text, kind) {
  $('message').textContent = text;
  $('message').className = kind || '';
}

async function picksChanged() {
  const ids = picks.map((v) => inputIds[v]);
  $('picks').textContent = picks.length ? picks.map((v, k) => `p${k + 1} = ${inputIds[v]}`).join('  ') : 'click the surface near the boundary: p1, p2, p3, p4 in turn';
  $('corners-arg').textContent = '';
  setMessage('');
  drawOverlays(picks.length ? picks : result.corner_vertices || null);
  if (picks.length && result.method !== 'quadrilateral') {  // refused whatever the corners (module.cpp)
    setMessage(cornerError(picks, boundary, inputIds, result.method), 'error');
    return;
  }
  if (picks.length < 4) return;
  const error = cornerError(picks, boundary, inputIds, result.method);
  if (error) { setMessage(error, 'error'); return; }
  $('corners-arg').textContent = `--corners ${ids.join(',')}`;
  if (!data.live) {
    setMessage('this page is static: the checkerboard is for the corners it was made with; conformod serve recomputes on click');
    return;
  }
  setMessage('computing...', 'busy');
  const sent = picks.slice();
  try {
    // data.token: the per-run secret of `conformod serve`, which refuses API requests without it.
    const response = await fetch('api/module', { method: 'POST', body: JSON.stringify({ corners: ids }),
                                                 headers: { 'Content-Type': 'application/json', 'X-Conformod-Token': data.token } });
    const body = await response.json();
    if (picks.join() !== sent.join()) return;  // picked again meanwhile
    if (!response.ok) { setMessage(body.error, 'error'); return; }
    showResult(body);
    setMessage(`recomputed for --corners ${body.corners.join(',')}`);
  } catch (e) {
    setMessage(`server unreachable: ${e.message}`, 'error');
  }
}

surfaceView.renderer.domElement.addEventListener('pointerdown', (e) => { down = [e.clientX, e.clientY]; });
surfaceView.renderer.domElement.addEventListener('pointerup', (e) => {
  if (!down || Math.hypot(e.clientX - down[0], e.clientY - down[1]) > 4) return;  // a drag rotates, a click picks
  const h = hit(surfaceView, surfaceMesh, e);
  const v = h ? nearestBoundaryVertex(h.point) : boundaryVertexOnScreen(e, 12);
  if (v < 0) return;
  if (picks.length === 4) picks.length = 0;
  picks.push(v);
  picksChanged();
});
$('undo').addEventListener('click', () => { picks.pop(); picksChanged(); });
$('clear').addEventListener('click', () => { picks.length = 0; picksChanged(); });
$('copy').addEventListener('click', () => navigator.clipboard?.writeText($('corners-arg').textContent));

// ---- layout -----------------------------------------------------------------------------------------------------
let first = true;
function resize() {
  for (const view of [surfaceView, planeView]) {
    const w = view.container.clientWidth, h = view.container.clientHeight;
    view.renderer.setSize(w, h, true);
    if (view.camera.isPerspectiveCamera) { view.camera.aspect = w / Math.max(1, h); view.camera.updateProjectionMatrix(); }
  }
  if (first) fitSurfaceCamera();
  first = false;
  if (uv) fitPlaneCamera();
  requestRender();
}
window.addEventListener('resize', resize);

$('title').textContent = data.title;
$('summary').textContent = `${mesh.input_vertices} vertices, ${mesh.input_faces} faces` + (data.live ? ' - live (conformod serve)' : '');
$('display-note').textContent = mesh.decimated
  ? `Display mesh: ${mesh.display_triangles} of ${mesh.triangles} triangles (vertex clustering). Vertex ids, positions, hover and corner picking use the full mesh.`
  : `Display mesh: all ${mesh.triangles} triangles.`;
resize();
showResult(data.result);
if (mesh.decimated) setTimeout(() => { grid ??= buildGrid(); }, 0);  // before the first hover needs it

// Hooks for the browser tests: page coordinates of a vertex (by input id) in either view.
function screenOf(view, p) {
  const rect = view.renderer.domElement.getBoundingClientRect();
  const q = p.clone().project(view.camera);
  return { x: rect.left + (q.x + 1) / 2 * rect.width, y: rect.top + (1 - q.y) / 2 * rect.height };
}
function internalOf(id) { return inputIds.indexOf(id); }
window.conformod = {
  surfacePoint: (id) => screenOf(surfaceView, vertex3(internalOf(id))),
  planePoint: (id) => screenOf(planeView, vertex2(internalOf(id))),
  result: () => result,
  hoverMarks: () => ({ visible: hoverMarks.surface.visible, surface: hoverMarks.surface.position.toArray(),
                       plane: hoverMarks.plane.position.toArray().slice(0, 2) }),
  lastHoverMs: () => lastHoverMs,
  vertexUv: (id) => { const v = internalOf(id); return [uv[2 * v], uv[2 * v + 1]]; },
  boundaryIds: () => boundary.loops.map((loop) => loop.map((v) => inputIds[v])),
  ready: true,
};

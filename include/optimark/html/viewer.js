// optimark's viewer: the page's own code. three.js (Debian's libjs-three, inlined before this
// script) draws; this file decodes the page's data, builds the scene and wires the panels.
// html/page.hpp writes the page and inlines this file: viewer_assets/embed.cmake embeds it into
// the tool and the Python module at build time, html/assets.hpp's read_viewer_assets() reads it
// from next to the headers. window.optimarkViewer (at the end) is for tests and scripts.
(function () {
  'use strict';
  const $ = (id) => document.getElementById(id);
  const data = JSON.parse($('optimark-data').textContent);

  // --- the page's binary blocks (little-endian, base64) ---
  function bytesOf(id) {
    const text = $(id).textContent.trim();
    const bin = atob(text);
    const bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
    return new DataView(bytes.buffer);
  }
  function floats(id, n) {
    const dv = bytesOf(id), out = new Float32Array(n);
    for (let i = 0; i < n; ++i) out[i] = dv.getFloat32(4 * i, true);
    return out;
  }
  function uints(id, n) {
    const dv = bytesOf(id), out = new Uint32Array(n);
    for (let i = 0; i < n; ++i) out[i] = dv.getUint32(4 * i, true);
    return out;
  }

  // --- positions: frames x markers x 3, NaN where missing ---
  let M, frameCount, pos, centre;
  if (data.frames) {
    const F = data.frames;
    M = F.markers;
    frameCount = F.count;
    centre = [0, 1, 2].map((a) => F.lo[a] + 32767 * F.step[a]);
    pos = new Float32Array(frameCount * M * 3);
    const dv = bytesOf('optimark-positions');
    for (let i = 0; i < pos.length; ++i) {
      const c = dv.getUint16(2 * i, true), a = i % 3;
      pos[i] = c === 65535 ? NaN : F.lo[a] + c * F.step[a] - centre[a];
    }
  } else {  // influence on the dense markers: one still frame of the weights' vertices
    M = data.vertices.count;
    frameCount = 1;
    pos = floats('optimark-vertices', 3 * M);  // already about the centre (influence_page.hpp)
    centre = data.vertices.centre;
  }
  const names = data.markers.names;
  const byName = new Map(names.map((n, i) => [n, i]));
  let frame = 0;
  function at(m, f) {
    const b = (f * M + m) * 3;
    const x = pos[b];
    return Number.isNaN(x) ? null : [x, pos[b + 1], pos[b + 2]];
  }

  // --- colours ---
  function hex(h) {
    const v = parseInt(h.slice(1), 16);
    return [((v >> 16) & 255) / 255, ((v >> 8) & 255) / 255, (v & 255) / 255];
  }
  const palette = data.markers.palette.map(hex);
  const cluster = data.markers.cluster;  // global cluster number per marker, -1 = none
  const grey = [0.55, 0.57, 0.6], dim = [0.4, 0.42, 0.46];
  // Low error blue, high red (ColorBrewer RdYlBu, reversed): readable on the dark stage.
  const ramp = ['#4575b4', '#91bfdb', '#e0f3f8', '#fee090', '#fc8d59', '#d73027'].map(hex);
  function rampColour(t) {
    if (!(t >= 0)) t = 0;
    if (t > 1) t = 1;
    const x = t * (ramp.length - 1), i = Math.min(Math.floor(x), ramp.length - 2), u = x - i;
    return [0, 1, 2].map((k) => ramp[i][k] * (1 - u) + ramp[i + 1][k] * u);
  }
  let scalar = null, scalarTop = 1;  // per-marker value shown as colour (errors, weights)
  let selected = -1;                  // the marker clicked
  function colourOf(m) {
    if (scalar) {
      const v = scalar[m];
      return Number.isNaN(v) ? grey : rampColour(v / scalarTop);
    }
    const c = cluster[m];
    if (selected >= 0 && cluster[selected] >= 0 && c !== cluster[selected]) return dim;
    return c >= 0 ? palette[c % palette.length] : grey;
  }

  // --- the scene ---
  const canvas = $('view');
  const stage = $('stage');
  const renderer = new THREE.WebGLRenderer({canvas: canvas, antialias: true, preserveDrawingBuffer: true});
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0x1e2228);
  const camera = new THREE.PerspectiveCamera(30, 1, 1, 1e6);
  scene.add(camera);
  scene.add(new THREE.AmbientLight(0xffffff, 0.55));
  const light = new THREE.DirectionalLight(0xffffff, 0.6);
  light.position.set(0.3, 0.5, 1);
  camera.add(light);
  // OrbitControls takes the camera's up when it is made, so frameView makes it anew.
  let controls = null;

  // Round point sprites: a disc, and a disc with a dark rim (layout markers), a rim alone (twins).
  function sprite(fill, rim) {
    const c = document.createElement('canvas');
    c.width = c.height = 64;
    const g = c.getContext('2d');
    g.beginPath();
    g.arc(32, 32, 29, 0, 2 * Math.PI);
    if (fill) {
      g.fillStyle = '#ffffff';
      g.fill();
    }
    if (rim) {
      g.lineWidth = 7;
      g.strokeStyle = rim;
      g.stroke();
    }
    return new THREE.CanvasTexture(c);
  }
  function cloud(size, texture) {
    const g = new THREE.BufferGeometry();
    const material = new THREE.PointsMaterial({size: size, sizeAttenuation: false, vertexColors: THREE.VertexColors,
                                               map: texture, alphaTest: 0.5});
    const points = new THREE.Points(g, material);
    points.frustumCulled = false;
    scene.add(points);
    return {g: g, points: points, drawn: [], world: []};
  }
  // Fill a cloud with the markers `list` whose position `where(m)` is known (missing: not drawn).
  function fill(cl, list, where, colour) {
    const p = new Float32Array(3 * list.length), c = new Float32Array(3 * list.length);
    cl.drawn = [];
    cl.world = [];
    let n = 0;
    for (const m of list) {
      const q = where(m);
      if (!q) continue;
      const col = colour(m);
      for (let k = 0; k < 3; ++k) {
        p[3 * n + k] = q[k];
        c[3 * n + k] = col[k];
      }
      cl.drawn.push(m);
      cl.world.push(q);
      ++n;
    }
    cl.g.setAttribute('position', new THREE.BufferAttribute(p, 3));
    cl.g.setAttribute('color', new THREE.BufferAttribute(c, 3));
    cl.g.setDrawRange(0, n);
  }

  const all = Array.from({length: M}, (_, i) => i);
  const dense = cloud(M > 5000 ? 3 : 6, sprite(true, null));
  const chosen = cloud(15, sprite(true, '#111111'));
  const twins = cloud(17, sprite(false, '#ffffff'));
  let layout = data.layout.markers.slice();  // marker numbers (layout, evaluate) of the layout markers
  const fixedLayout = data.layout.positions ? data.layout.positions.map((q) => q.map((v, k) => v - centre[k])) : null;

  // The mesh, under the markers (positions in the capture's frame, as given).
  let mesh = null;
  if (data.mesh) {
    const g = new THREE.BufferGeometry();
    const v = floats('optimark-mesh-vertices', 3 * data.mesh.vertices);
    for (let i = 0; i < v.length; ++i) v[i] -= centre[i % 3];
    g.setAttribute('position', new THREE.BufferAttribute(v, 3));
    g.setIndex(new THREE.BufferAttribute(uints('optimark-mesh-faces', 3 * data.mesh.faces), 1));
    g.computeVertexNormals();
    const material = new THREE.MeshLambertMaterial({color: 0xc9ccd1, side: THREE.DoubleSide, polygonOffset: true,
                                                    polygonOffsetFactor: 1, polygonOffsetUnits: 1});
    mesh = new THREE.Mesh(g, material);
    scene.add(mesh);
  }

  // Labels of the layout markers: HTML over the canvas, placed at each render.
  const labels = $('labels');
  function labelText(i) {
    return fixedLayout ? data.layout.names[i] : names[layout[i]];
  }
  function rebuildLabels() {
    labels.textContent = '';
    layout.forEach((_, i) => {
      const d = document.createElement('div');
      d.className = 'label';
      d.textContent = labelText(i);
      labels.appendChild(d);
    });
  }

  function layoutWhere(i) {
    return fixedLayout ? fixedLayout[i] : at(layout[i], frame);
  }
  function update() {
    if (!data.hide_dense) fill(dense, all, (m) => at(m, frame), colourOf);
    fill(chosen, layout.map((_, i) => i), layoutWhere, (i) => (fixedLayout ? [1, 1, 1] : colourOf(layout[i])));
    const tw = data.layout.twins || [];
    fill(twins, tw.map((_, i) => i), (i) => tw[i].position.map((v, k) => v - centre[k]), () => [1, 1, 1]);
    if (mesh && data.influence) {
      const w = scalar, n = data.mesh.vertices, c = new Float32Array(3 * n);
      for (let i = 0; i < n; ++i) {
        const col = w ? rampColour(w[i] / scalarTop) : [0.8, 0.8, 0.82];
        for (let k = 0; k < 3; ++k) c[3 * i + k] = col[k];
      }
      mesh.geometry.setAttribute('color', new THREE.BufferAttribute(c, 3));
      mesh.material.vertexColors = THREE.VertexColors;
      mesh.material.color.set(0xffffff);
      mesh.material.needsUpdate = true;
    }
    render();
  }

  function toScreen(q) {
    const v = new THREE.Vector3(q[0], q[1], q[2]).project(camera);
    return {x: (v.x + 1) / 2 * stage.clientWidth, y: (1 - v.y) / 2 * stage.clientHeight, front: v.z < 1};
  }
  function render() {
    renderer.render(scene, camera);
    const divs = labels.children;
    for (let i = 0; i < divs.length; ++i) {
      const q = layoutWhere(i);
      const s = q && toScreen(q);
      if (!s || !s.front) {
        divs[i].style.display = 'none';
        continue;
      }
      divs[i].style.display = '';
      divs[i].style.left = (s.x + 9) + 'px';
      divs[i].style.top = (s.y - 18) + 'px';
    }
  }

  function resize() {
    const w = stage.clientWidth, h = stage.clientHeight;
    renderer.setSize(w, h, false);
    camera.aspect = w / Math.max(h, 1);
    camera.updateProjectionMatrix();
    render();
  }
  // Frame the capture: look at its front with its up axis up (data.view, html/up_axis.hpp: the
  // tool's --up, or chosen from the data), from far enough that the bounds fit. The Up control
  // turns the stage to any signed axis; each has its front in data.view.fronts.
  const view = data.view || {up: '+y', front: '+z', automatic: false, reason: '', fronts: {}};
  function unit(name) {
    const v = [0, 0, 0];
    v['xyz'.indexOf(name[1])] = name[0] === '-' ? -1 : 1;
    return v;
  }
  function frameView(upName) {
    const front = unit(view.fronts[upName] || (upName[1] === 'z' ? '+y' : '+z')), up = unit(upName);
    let lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (let i = 0; i < pos.length; i += 3)
      if (!Number.isNaN(pos[i]))
        for (let k = 0; k < 3; ++k) {
          lo[k] = Math.min(lo[k], pos[i + k]);
          hi[k] = Math.max(hi[k], pos[i + k]);
        }
    if (!(lo[0] <= hi[0])) lo = hi = [0, 0, 0];
    const mid = [0, 1, 2].map((k) => (lo[k] + hi[k]) / 2);
    const size = Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1);
    const depth = front.reduce((s, f, k) => s + Math.abs(f) * (hi[k] - lo[k]), 0);
    const d = 1.15 * size / (2 * Math.tan((camera.fov * Math.PI) / 360)) + depth / 2;
    camera.up.set(up[0], up[1], up[2]);
    camera.position.set(mid[0] + d * front[0], mid[1] + d * front[1], mid[2] + d * front[2]);
    camera.near = d / 100;
    camera.far = d * 100;
    camera.updateProjectionMatrix();
    if (controls) controls.dispose();
    controls = new THREE.OrbitControls(camera, canvas);
    controls.addEventListener('change', render);
    controls.target.set(mid[0], mid[1], mid[2]);
    camera.lookAt(controls.target);
    controls.update();
  }
  frameView(view.up);
  (function upControl() {
    const sel = $('up');
    if (!sel) return;
    for (const a of ['+x', '-x', '+y', '-y', '+z', '-z']) {
      const o = document.createElement('option');
      o.value = a;
      o.textContent = a + (a === view.up ? (view.automatic ? ' (chosen from the data)' : ' (given)') : '');
      sel.appendChild(o);
    }
    sel.value = view.up;
    $('up-reason').textContent = view.automatic ? view.reason : '';
    sel.addEventListener('change', () => {
      frameView(sel.value);
      render();
    });
  })();

  // --- picking: the nearest layout marker on screen within 12 px, else a dense one within 6 ---
  function nearest(cl, x, y, radius) {
    let best = -1, bd = radius * radius;
    for (let i = 0; i < cl.world.length; ++i) {
      const s = toScreen(cl.world[i]);
      if (!s.front) continue;
      const d = (s.x - x) * (s.x - x) + (s.y - y) * (s.y - y);
      if (d <= bd) {
        bd = d;
        best = i;
      }
    }
    return best;
  }
  const info = $('info');
  function line(label, value) {
    const p = document.createElement('div');
    const b = document.createElement('b');
    b.textContent = label + ': ';
    p.appendChild(b);
    p.appendChild(document.createTextNode(value));
    info.appendChild(p);
  }
  function showMarker(m, layoutIndex) {
    info.textContent = '';
    const h = document.createElement('div');
    h.className = 'name';
    h.id = 'selected-name';
    h.textContent = layoutIndex >= 0 && fixedLayout ? data.layout.names[layoutIndex] : names[m];
    info.appendChild(h);
    if (m < 0) {  // influence page, a layout marker
      selectWeights(layoutIndex);
      line('layout marker', 'weights shown as colour (0 to ' + scalarTop.toFixed(2) + ')');
      return;
    }
    const r = data.markers.region[m];
    line('region', r >= 0 ? data.regions[r].name : 'none (excluded)');
    const c = cluster[m];
    if (c >= 0) {
      const members = cluster.reduce((n, k) => n + (k === c ? 1 : 0), 0);
      const rep = data.markers.representative[c];
      line(m === rep ? 'layout marker of' : 'in the cluster of', names[rep]);
      line('cluster members', members + ' (highlighted)');
    }
    const disp = data.markers.largest_displacement_mm;
    if (disp && disp[m] != null) line('largest displacement', disp[m].toFixed(2) + ' mm');
    if (data.evaluation && scalar) line('held-out RMSE', Number.isNaN(scalar[m]) ? 'not evaluated' : scalar[m].toFixed(3) + ' mm');
  }
  let down = null;
  canvas.addEventListener('pointerdown', (e) => { down = [e.clientX, e.clientY]; });
  canvas.addEventListener('pointerup', (e) => {
    if (!down || Math.abs(e.clientX - down[0]) + Math.abs(e.clientY - down[1]) > 4) return;
    const rect = canvas.getBoundingClientRect(), x = e.clientX - rect.left, y = e.clientY - rect.top;
    let li = nearest(chosen, x, y, 12), m = -1;
    if (li >= 0) {
      li = chosen.drawn[li];
      m = fixedLayout ? -1 : layout[li];
    } else if (nearest(twins, x, y, 12) >= 0) {  // a mirrored twin: its name and its original
      const t = data.layout.twins[twins.drawn[nearest(twins, x, y, 12)]];
      selected = byName.has(t.mirror_of) ? byName.get(t.mirror_of) : -1;
      info.textContent = '';
      const h = document.createElement('div');
      h.className = 'name';
      h.id = 'selected-name';
      h.textContent = t.name;
      info.appendChild(h);
      line('mirrored twin of', t.mirror_of + ' (its cluster highlighted), at rest');
      update();
      return;
    } else {
      const d = data.hide_dense ? -1 : nearest(dense, x, y, 6);
      if (d < 0) {
        selected = -1;
        info.textContent = 'Click a marker.';
        update();
        return;
      }
      m = dense.drawn[d];
    }
    selected = m;
    showMarker(m, li);
    update();
  });

  // --- the timeline ---
  const slider = $('frame'), play = $('play'), frameLabel = $('frame-label');
  let playing = false, startTime = 0, startFrame = 0;
  function setFrame(f) {
    frame = ((f % frameCount) + frameCount) % frameCount;
    slider.value = String(frame);
    if (data.frames) {
      const captureFrame = frame * data.frames.stride;
      frameLabel.textContent = 'frame ' + captureFrame + ' of ' + data.frames.capture_frames + ' (' +
                               (captureFrame / data.frames.capture_rate).toFixed(2) + ' s)';
    }
    update();
  }
  if (frameCount > 1) {
    slider.max = String(frameCount - 1);
    slider.addEventListener('input', () => setFrame(parseInt(slider.value, 10)));
    play.addEventListener('click', () => {
      playing = !playing;
      play.textContent = playing ? 'Pause' : 'Play';
      startTime = performance.now();
      startFrame = frame;
      if (playing) requestAnimationFrame(tick);
    });
  } else {
    $('timeline').style.display = 'none';
  }
  function tick(now) {
    if (!playing) return;
    const f = startFrame + Math.floor(((now - startTime) / 1000) * data.frames.rate);
    if (f % frameCount !== frame) setFrame(f);
    requestAnimationFrame(tick);
  }

  // --- the evaluate page: method and K choose the row whose per-marker error colours the face ---
  let selectWeights = () => {};
  function legend(top, unit) {
    const l = $('legend');
    l.style.display = '';
    $('legend-bar').style.background =
        'linear-gradient(to right, ' + ramp.map((c) => 'rgb(' + c.map((v) => Math.round(255 * v)).join(',') + ')').join(',') + ')';
    $('legend-lo').textContent = '0';
    $('legend-hi').textContent = '\u2265 ' + top.toFixed(2) + ' ' + unit;
  }
  if (data.evaluation) {
    const E = data.evaluation, method = $('method'), count = $('count');
    const errors = E.rows.map((_, i) => floats('optimark-error-' + i, E.markers.length));
    const methods = [...new Set(E.rows.map((r) => r.method))];
    methods.forEach((m) => method.add(new Option(m, m)));
    function counts() {
      const keep = count.value;
      count.textContent = '';
      E.rows.forEach((r) => { if (r.method === method.value) count.add(new Option('K = ' + r.K, String(r.K))); });
      if ([...count.options].some((o) => o.value === keep)) count.value = keep;
    }
    function show() {
      const i = E.rows.findIndex((r) => r.method === method.value && String(r.K) === count.value);
      if (i < 0) return;
      const row = E.rows[i];
      scalar = new Float32Array(M).fill(NaN);
      E.markers.forEach((m, j) => { scalar[m] = errors[i][j]; });
      scalarTop = E.scale_mm;
      layout = row.layout.slice();
      rebuildLabels();
      $('row-summary').textContent = row.method + ', K = ' + row.K + ': ' + E.error_label + ' ' + row.rmse_mm.toFixed(3) + ' mm';
      drivingTable(row.driving);
      if (selected >= 0) showMarker(selected, -1);
      update();
    }
    // evaluate --driving-models: the row's rigs (influence, linear, sparse), in a table made here
    // so that pages without them keep their markup.
    function drivingTable(rigs) {
      let t = $('driving');
      if (!rigs) { if (t) t.remove(); return; }
      if (!t) {
        t = document.createElement('table');
        t.id = 'driving';
        t.style.cssText = 'border-collapse:collapse;margin:0 0 8px;font-size:12px';
        $('row-summary').after(t);
      }
      t.textContent = '';
      const head = t.insertRow();
      ['driving rig', 'RMSE', 'p95', 'max', 'edge RMSE (mm)'].forEach((h) => {
        const c = document.createElement('th');
        c.textContent = h;
        c.style.cssText = 'text-align:left;padding:1px 6px 1px 0';
        head.appendChild(c);
      });
      rigs.forEach((m) => {
        const r = t.insertRow();
        r.dataset.model = m.model;
        [m.model, m.rmse_mm, m.p95_mm, m.max_mm, m.edge_rmse_mm].forEach((v, i) => {
          const c = r.insertCell();
          c.textContent = i === 0 ? v : (v === undefined ? '-' : v.toFixed(3));
          c.style.padding = '1px 6px 1px 0';
        });
      });
    }
    method.addEventListener('change', () => { counts(); show(); });
    count.addEventListener('change', show);
    $('chart').innerHTML = E.chart_svg;
    legend(E.scale_mm, 'mm');
    const first = E.rows.findIndex((r) => r.method === E.initial.method && r.K === E.initial.K);
    method.value = E.rows[Math.max(first, 0)].method;
    counts();
    count.value = String(E.rows[Math.max(first, 0)].K);
    show();
  }

  // --- the influence page: choose a layout marker, see its weights ---
  if (data.influence) {
    const I = data.influence, target = $('target');
    const weights = I.names.map((_, k) => floats('optimark-weights-' + k, I.vertex_count));
    I.names.forEach((n, k) => target.add(new Option(n, String(k))));
    selectWeights = (k) => {
      target.value = String(k);
      const w = weights[k];
      scalar = w;
      scalarTop = Math.max(1e-12, w.reduce((a, b) => Math.max(a, b), 0));
      legend(scalarTop, '(weight)');
      update();
    };
    target.addEventListener('change', () => selectWeights(parseInt(target.value, 10)));
    selectWeights(0);
  }

  // --- the panels ---
  const summary = $('summary');
  for (const s of data.summary) {
    const p = document.createElement('div');
    p.textContent = s;
    summary.appendChild(p);
  }
  const regions = $('regions');
  for (const r of data.regions) {
    const li = document.createElement('li');
    li.textContent = r.name + ': ' + r.markers + (r.layout !== undefined ? ' \u2192 ' + r.layout : ' markers');
    regions.appendChild(li);
  }
  $('credit').textContent = data.credit || '';
  $('quantisation').textContent = data.frames
      ? 'Positions stored at 16 bits per axis: at most ' + data.frames.max_error_mm.toPrecision(2) + ' mm off per axis' +
        (data.frames.stride > 1 ? '; every ' + data.frames.stride + '-th frame' : '') + '.'
      : '';

  rebuildLabels();
  window.addEventListener('resize', resize);
  resize();
  setFrame(0);

  // For tests and scripts: where things are drawn, and the frame.
  window.optimarkViewer = {
    ready: true,
    frameCount: frameCount,
    frame: () => frame,
    setFrame: setFrame,
    names: () => names.slice(),
    markerIndex: (name) => (byName.has(name) ? byName.get(name) : -1),
    // Screen position (CSS px, page coordinates) of a marker at the current frame, or null.
    screenOf: (name) => {
      let q = null;
      const twin = (data.layout.twins || []).find((t) => t.name === name);
      if (fixedLayout && data.layout.names.indexOf(name) >= 0) q = fixedLayout[data.layout.names.indexOf(name)];
      else if (byName.has(name)) q = at(byName.get(name), frame);
      else if (twin) q = twin.position.map((v, k) => v - centre[k]);
      if (!q) return null;
      const s = toScreen(q), rect = canvas.getBoundingClientRect();
      return {x: rect.left + s.x, y: rect.top + s.y};
    },
    // The stage's up axis and front ("+y", ...), and turning it (what the Up control does).
    up: () => [camera.up.x, camera.up.y, camera.up.z],
    view: () => view,
    setUp: (name) => {
      frameView(name);
      render();
    },
    drawnCount: () => dense.drawn.length,
    isDrawn: (name) => dense.drawn.indexOf(byName.get(name)) >= 0,
    colourOf: (name) => colourOf(byName.get(name)),
    layoutNames: () => layout.map((_, i) => labelText(i)),
    // The canvas pixel (RGBA) at CSS px (x, y) of the page, freshly rendered.
    pixelAt: (x, y) => {
      render();
      const gl = renderer.getContext(), rect = canvas.getBoundingClientRect();
      const r = canvas.width / rect.width;
      const px = Math.round((x - rect.left) * r), py = Math.round(canvas.height - (y - rect.top) * r);
      const out = new Uint8Array(4);
      gl.readPixels(px, py, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, out);
      return Array.from(out);
    },
  };
})();

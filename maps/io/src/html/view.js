// The 3D view of a map written by rangemap (maps/io/src/HtmlView.cpp), run with three.js r111
// (Debian's libjs-three) embedded in the same page. `RANGEMAP_VIEW` holds the data: occupied and
// free cells as base64 Int32 voxel indices (x y z per cell) with a level each (edge =
// resolution·2^level), optional RGB colours, the trajectory and the run's statistics.
(function () {
  "use strict";
  const view = window.RANGEMAP_VIEW;
  const body = document.body;
  const errors = [];
  window.addEventListener("error", (e) => { errors.push(String(e.message)); body.dataset.errors = errors.length; });
  body.dataset.errors = 0;

  function decode(base64, Type) {
    const bytes = Uint8Array.from(atob(base64), (c) => c.charCodeAt(0));
    return new Type(bytes.buffer);
  }

  // Turbo colour map (Google's polynomial approximation), t in [0, 1].
  function turbo(t) {
    t = Math.min(1, Math.max(0, t));
    const r = 0.13572138 + t * (4.61539260 + t * (-42.66032258 + t * (132.13108234 + t * (-152.94239396 + t * 59.28637943))));
    const g = 0.09140261 + t * (2.19418839 + t * (4.84296658 + t * (-14.18503333 + t * (4.27729857 + t * 2.82956604))));
    const b = 0.10667330 + t * (12.64194608 + t * (-60.58204836 + t * (110.36276771 + t * (-89.90310912 + t * 27.34824973))));
    return [r, g, b].map((v) => Math.min(1, Math.max(0, v)));
  }

  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(window.innerWidth, window.innerHeight);
  document.getElementById("canvas").appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf4f4f4);
  scene.add(new THREE.AmbientLight(0xffffff, 0.55));
  const sun = new THREE.DirectionalLight(0xffffff, 0.6);
  sun.position.set(0.4, 0.6, 1.0);
  scene.add(sun);

  const res = view.resolution;
  const origin = view.origin;  // world position of the map frame; cells are drawn in the map frame
  const occupied = decode(view.occupied.index, Int32Array);
  const occupiedLevels = decode(view.occupied.level, Uint8Array);
  const free = decode(view.free.index, Int32Array);
  const freeLevels = decode(view.free.level, Uint8Array);
  const colours = view.occupied.rgb ? decode(view.occupied.rgb, Uint8Array) : null;
  const count = occupiedLevels.length;

  const bounds = new THREE.Box3();
  const cellCentre = (index, levels, i) => {
    const edge = res * (1 << levels[i]);
    return [0, 1, 2].map((k) => index[3 * i + k] * res + edge / 2);
  };
  for (let i = 0; i < count; ++i) bounds.expandByPoint(new THREE.Vector3(...cellCentre(occupied, occupiedLevels, i)));
  for (const p of view.trajectory) bounds.expandByPoint(new THREE.Vector3(p[0] - origin[0], p[1] - origin[1], p[2] - origin[2]));
  if (bounds.isEmpty()) bounds.set(new THREE.Vector3(-1, -1, -1), new THREE.Vector3(1, 1, 1));
  const zMin = bounds.min.z, zMax = bounds.max.z;

  // Occupied cells: one instanced cube mesh, colour per instance.
  const cube = new THREE.BoxBufferGeometry(1, 1, 1);
  const heightColours = new Float32Array(3 * count), voxelColours = new Float32Array(3 * count);
  const cubes = new THREE.InstancedMesh(cube, new THREE.MeshLambertMaterial({ vertexColors: THREE.VertexColors }), Math.max(count, 1));
  const m = new THREE.Matrix4();
  for (let i = 0; i < count; ++i) {
    const c = cellCentre(occupied, occupiedLevels, i), edge = res * (1 << occupiedLevels[i]);
    m.makeScale(edge, edge, edge).setPosition(c[0], c[1], c[2]);
    cubes.setMatrixAt(i, m);
    heightColours.set(turbo((c[2] - zMin) / Math.max(zMax - zMin, 1e-9)), 3 * i);
    if (colours) voxelColours.set([colours[3 * i] / 255, colours[3 * i + 1] / 255, colours[3 * i + 2] / 255], 3 * i);
  }
  cubes.count = count;
  const colourAttribute = new THREE.InstancedBufferAttribute(heightColours.slice(), 3);
  cube.setAttribute("color", colourAttribute);
  scene.add(cubes);

  // Free space: a translucent slice of the free cells that contain the chosen height.
  const square = new THREE.PlaneBufferGeometry(1, 1);
  const sliceMesh = new THREE.InstancedMesh(square, new THREE.MeshBasicMaterial({ color: 0x33aa55, transparent: true, opacity: 0.35,
    side: THREE.DoubleSide, depthWrite: false }), Math.max(freeLevels.length, 1));
  sliceMesh.visible = false;
  scene.add(sliceMesh);
  function showSlice(z) {
    let n = 0;
    for (let i = 0; i < freeLevels.length; ++i) {
      const edge = res * (1 << freeLevels[i]), z0 = free[3 * i + 2] * res;
      if (z < z0 || z >= z0 + edge) continue;
      m.makeScale(edge, edge, 1).setPosition(free[3 * i] * res + edge / 2, free[3 * i + 1] * res + edge / 2, z);
      sliceMesh.setMatrixAt(n++, m);
    }
    sliceMesh.count = n;
    sliceMesh.instanceMatrix.needsUpdate = true;
    body.dataset.sliceCells = n;
    document.getElementById("slice-label").textContent = `z = ${(z + origin[2]).toFixed(2)} m, ${n} free cells`;
    render();
  }

  // The trajectory: a line through the frame positions, and a dot at each.
  const path = new THREE.Group();
  if (view.trajectory.length) {
    const pts = view.trajectory.map((p) => new THREE.Vector3(p[0] - origin[0], p[1] - origin[1], p[2] - origin[2]));
    path.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints(pts), new THREE.LineBasicMaterial({ color: 0xd62728 })));
    path.add(new THREE.Points(new THREE.BufferGeometry().setFromPoints(pts), new THREE.PointsMaterial({ color: 0xd62728, size: 6, sizeAttenuation: false })));
  }
  scene.add(path);

  // Axes at the map frame's origin and a 1 m grid under the map (the scale).
  const size = bounds.getSize(new THREE.Vector3());
  const span = Math.max(size.x, size.y, size.z, 1);
  scene.add(new THREE.AxesHelper(Math.max(res * 10, span / 10)));
  const gridSize = Math.ceil(Math.max(size.x, size.y) + 2);
  const grid = new THREE.GridHelper(gridSize, gridSize, 0xaaaaaa, 0xdddddd);
  grid.rotation.x = Math.PI / 2;
  const centre = bounds.getCenter(new THREE.Vector3());
  grid.position.set(Math.round(centre.x), Math.round(centre.y), zMin - res / 2);
  scene.add(grid);

  const camera = new THREE.PerspectiveCamera(50, window.innerWidth / window.innerHeight, span / 1000, span * 100);
  camera.up.set(0, 0, 1);
  camera.position.set(centre.x - 1.2 * span, centre.y - 1.4 * span, centre.z + 1.0 * span);
  const controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.target.copy(centre);
  controls.update();
  // Drawn on demand (a change of view or of what is shown), not every animation frame: a still
  // map costs nothing, which also keeps software WebGL (headless tests) fast.
  function render() {
    renderer.render(scene, camera);
    body.dataset.rendered = 1;
  }
  controls.addEventListener("change", render);

  // The panel: statistics, what is shown, the toggles.
  const stats = document.getElementById("stats");
  for (const [k, v] of view.statistics) {
    const row = stats.insertRow();
    row.insertCell().textContent = k;
    const cell = row.insertCell();
    if (v.length <= 48) {
      cell.textContent = v;
      continue;
    }
    // Long values (the effective configuration) fold away.
    const details = document.createElement("details"), summary = document.createElement("summary");
    summary.textContent = v.slice(0, 32) + "…";
    details.append(summary, Object.assign(document.createElement("div"), { textContent: v }));
    cell.append(details);
  }
  document.getElementById("shown").textContent = view.level > 0
    ? `showing ${count} cells of ${(res * (1 << view.level)).toFixed(3)} m: the map's ${view.voxels} voxels, down-sampled to stay under ${view.budget}`
    : `showing all ${view.voxels} occupied voxels`;
  const colourButton = document.getElementById("colour");
  colourButton.disabled = !colours;
  let byHeight = true;
  function toggleColour() {
    if (!colours) return;
    byHeight = !byHeight;
    colourAttribute.array.set(byHeight ? heightColours : voxelColours);
    colourAttribute.needsUpdate = true;
    colourButton.textContent = byHeight ? "colour: height (c)" : "colour: voxel (c)";
    render();
  }
  const slider = document.getElementById("height");
  slider.min = zMin, slider.max = zMax, slider.step = res, slider.value = (zMin + zMax) / 2;
  slider.oninput = () => showSlice(Number(slider.value));
  function toggleFree() {
    sliceMesh.visible = !sliceMesh.visible;
    sliceMesh.visible ? showSlice(Number(slider.value)) : render();
  }
  function toggleTrajectory() {
    path.visible = !path.visible;
    render();
  }
  colourButton.onclick = toggleColour;
  document.getElementById("free").onclick = toggleFree;
  document.getElementById("trajectory").onclick = toggleTrajectory;
  window.addEventListener("keydown", (e) => {
    if (e.key === "c") toggleColour();
    if (e.key === "f") toggleFree();
    if (e.key === "t") toggleTrajectory();
  });
  window.addEventListener("resize", () => {
    camera.aspect = window.innerWidth / window.innerHeight;
    camera.updateProjectionMatrix();
    renderer.setSize(window.innerWidth, window.innerHeight);
    render();
  });

  // The initial state from the address: #free=<z in metres, world>&colour=voxel&trajectory=0.
  const initial = new URLSearchParams(window.location.hash.slice(1));
  if (initial.has("free")) {
    slider.value = Number(initial.get("free")) - origin[2];
    toggleFree();
  }
  if (initial.get("colour") === "voxel") toggleColour();
  if (initial.get("trajectory") === "0") toggleTrajectory();

  body.dataset.voxels = view.voxels;
  body.dataset.cells = count;
  body.dataset.level = view.level;
  render();
})();

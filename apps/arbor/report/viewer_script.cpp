#include "viewer_script.hpp"

namespace arbor::report {

// Data layout (map_viewer.cpp writes it): points = Float32Array x,y,z relative to `centre`,
// intensity = Uint8Array (0..255 over the 2nd..98th percentile), zmin/zmax = the height colour
// range, tracks[i].xyz = Float32Array. Rendering happens on demand (OrbitControls' change event),
// not in an animation loop, so an open report costs no CPU while nobody touches it.
const char* const kViewerScript = R"JS(
(function () {
  var D = window.ARBOR_VIEWER;
  var host = document.getElementById('viewer');
  var note = document.getElementById('viewer-note');
  function decode(b64, Type) {
    var bin = atob(b64), n = bin.length, bytes = new Uint8Array(n);
    for (var i = 0; i < n; i++) bytes[i] = bin.charCodeAt(i);
    return new Type(bytes.buffer);
  }
  if (typeof THREE === 'undefined' || typeof THREE.OrbitControls === 'undefined')
    throw new Error('three.js or OrbitControls did not load');
  var renderer;
  try {
    renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
  } catch (e) {
    note.textContent = 'The 3D viewer needs WebGL, which this browser does not provide (' + e.message + ').';
    document.body.dataset.viewer = 'no-webgl';
    return;
  }
  var w = host.clientWidth, h = host.clientHeight;
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(w, h);
  host.appendChild(renderer.domElement);
  var scene = new THREE.Scene();
  scene.background = new THREE.Color(0x15191e);
  var r = D.radius;
  var camera = new THREE.PerspectiveCamera(55, w / h, r * 0.002, r * 50);
  camera.up.set(0, 0, 1);  // z is up in the map; OrbitControls orbits about camera.up
  camera.position.set(0.15 * r, -1.0 * r, 0.75 * r);
  var controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.target.set(0, 0, 0);
  controls.update();

  var stops = [[0.267, 0.005, 0.329], [0.229, 0.322, 0.546], [0.128, 0.567, 0.551],
               [0.369, 0.789, 0.383], [0.993, 0.906, 0.144]];
  function ramp(t, out, k) {
    t = t < 0 ? 0 : (t > 1 ? 1 : t);
    var f = t * (stops.length - 1), i = Math.min(Math.floor(f), stops.length - 2), u = f - i;
    for (var c = 0; c < 3; c++) out[k + c] = stops[i][c] * (1 - u) + stops[i + 1][c] * u;
  }
  var points = null, pos = null, inten = null, colors = null;
  if (D.points) {
    pos = decode(D.points, Float32Array);
    inten = D.intensity ? decode(D.intensity, Uint8Array) : null;
    colors = new Float32Array(pos.length);
    var geom = new THREE.BufferGeometry();
    geom.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    geom.setAttribute('color', new THREE.BufferAttribute(colors, 3));
    points = new THREE.Points(geom, new THREE.PointsMaterial(
        {size: 2, sizeAttenuation: false, vertexColors: THREE.VertexColors}));
    scene.add(points);
  }
  function colour(by) {
    if (!points) return;
    var n = pos.length / 3, span = Math.max(D.zmax - D.zmin, 1e-6);
    for (var i = 0; i < n; i++) {
      var t = (by === 'intensity' && inten) ? inten[i] / 255 : (pos[3 * i + 2] - D.zmin) / span;
      ramp(t, colors, 3 * i);
    }
    points.geometry.attributes.color.needsUpdate = true;
  }
  D.tracks.forEach(function (t) {
    var g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(decode(t.xyz, Float32Array), 3));
    // Drawn over the map (no depth test): inside a dense map the line would otherwise vanish.
    var line = new THREE.Line(g, new THREE.LineBasicMaterial({color: t.color, depthTest: false}));
    line.renderOrder = 1;
    scene.add(line);
  });
  function render() { renderer.render(scene, camera); }
  controls.addEventListener('change', render);
  var select = document.getElementById('viewer-colour');
  if (select) select.addEventListener('change', function () { colour(select.value); render(); });
  window.addEventListener('resize', function () {
    var ww = host.clientWidth, hh = host.clientHeight;
    camera.aspect = ww / hh;
    camera.updateProjectionMatrix();
    renderer.setSize(ww, hh);
    render();
  });
  colour('height');
  render();
  var rect = renderer.domElement.getBoundingClientRect();
  host.dataset.rect = [Math.round(rect.left + window.pageXOffset), Math.round(rect.top + window.pageYOffset),
                       Math.round(rect.width), Math.round(rect.height)].join(',');
  document.body.dataset.viewer = 'ready';
})();
)JS";

}  // namespace arbor::report

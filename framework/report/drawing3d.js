// The 3-D drawing both pages share (viewer.html, envelope.html): vectors, the orbit camera and its controls, the shaded
// capsules, spheres and axes, drawn on the page's canvas `view` (2-D context `vctx`) at the page's `azimuth`
// and `elevation` (deg). A projected point is [x, y, depth, pixels per cm].
function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
function cross(a, b) { return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]; }
function unit(a) { const n = Math.hypot(a[0], a[1], a[2]) || 1; return [a[0] / n, a[1] / n, a[2] / n]; }
function shade(hex, amount) {
  const v = parseInt(hex.slice(1), 16), c = [v >> 16, (v >> 8) & 255, v & 255];
  const m = c.map(x => Math.round(amount > 0 ? x + (255 - x) * amount : x * (1 + amount)));
  return "#" + m.map(x => x.toString(16).padStart(2, "0")).join("");
}

function camera() {
  const az = azimuth * Math.PI / 180, el = elevation * Math.PI / 180;
  const eye = [Math.cos(el) * Math.cos(az), Math.cos(el) * Math.sin(az), Math.sin(el)];
  const right = unit(cross([0, 0, 1], eye)), up = cross(eye, right);
  return { eye, right, up };
}

function drawCapsule(a, b, r, colour) {
  vctx.lineCap = "round";
  vctx.strokeStyle = shade(colour, -0.25); vctx.lineWidth = 2 * r * a[3];
  vctx.beginPath(); vctx.moveTo(a[0], a[1]); vctx.lineTo(b[0], b[1]); vctx.stroke();
  vctx.strokeStyle = colour; vctx.lineWidth = 1.5 * r * a[3];
  vctx.beginPath(); vctx.moveTo(a[0] - 0.15 * r * a[3], a[1] - 0.15 * r * a[3]);
  vctx.lineTo(b[0] - 0.15 * r * a[3], b[1] - 0.15 * r * a[3]); vctx.stroke();
  vctx.strokeStyle = shade(colour, 0.35); vctx.lineWidth = 0.5 * r * a[3];
  vctx.beginPath(); vctx.moveTo(a[0] - 0.4 * r * a[3], a[1] - 0.4 * r * a[3]);
  vctx.lineTo(b[0] - 0.4 * r * a[3], b[1] - 0.4 * r * a[3]); vctx.stroke();
}

function drawSphere(c, r, colour, alpha = 1) {
  const R = r * c[3];
  const g = vctx.createRadialGradient(c[0] - 0.35 * R, c[1] - 0.35 * R, 0.1 * R, c[0], c[1], R);
  g.addColorStop(0, shade(colour, 0.45)); g.addColorStop(0.7, colour); g.addColorStop(1, shade(colour, -0.3));
  vctx.globalAlpha = alpha; vctx.fillStyle = g;
  vctx.beginPath(); vctx.arc(c[0], c[1], R, 0, 2 * Math.PI); vctx.fill(); vctx.globalAlpha = 1;
}

function drawAxes(cam) {
  const o = [46, view.height - 46], names = ["x forward", "y left", "z up"], colours = ["#c0392b", "#27ae60", "#2c6fbb"];
  [[1, 0, 0], [0, 1, 0], [0, 0, 1]].forEach((axis, k) => {
    const x = o[0] + 30 * dot(axis, cam.right), y = o[1] - 30 * dot(axis, cam.up);
    if (Math.hypot(x - o[0], y - o[1]) < 6) return;  // an axis pointing at the viewer
    vctx.strokeStyle = colours[k]; vctx.lineWidth = 2; vctx.beginPath(); vctx.moveTo(o[0], o[1]); vctx.lineTo(x, y); vctx.stroke();
    vctx.fillStyle = colours[k]; vctx.font = "11px system-ui, sans-serif"; vctx.fillText(names[k], x + 3, y + 3);
  });
}

function orbitControls(redraw) {
  // The front, side, top and 3-D buttons (data-view, angles in VIEWS) and dragging on the view turn the camera.
  document.querySelectorAll("[data-view]").forEach(button => button.onclick = () => {
    [azimuth, elevation] = VIEWS[button.dataset.view];
    document.querySelectorAll("[data-view]").forEach(b => b.classList.toggle("on", b === button)); redraw();
  });
  let drag = null;
  view.onpointerdown = e => { drag = [e.clientX, e.clientY]; view.setPointerCapture(e.pointerId); };
  view.onpointerup = () => { drag = null; };
  view.onpointermove = e => {
    if (!drag) return;
    azimuth -= 0.5 * (e.clientX - drag[0]); elevation = Math.max(-89.9, Math.min(89.9, elevation + 0.5 * (e.clientY - drag[1])));
    drag = [e.clientX, e.clientY]; redraw();
  };
}

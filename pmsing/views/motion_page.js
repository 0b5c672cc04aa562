// pmsing's part of an exported motion page: camera framing, legend, s/t readout, force colours.
// Reads `pmsingMotion` (written by pmsing.views.meshcat_view.export_motion_html) and meshcat's `viewer`.
// URL options: ?legend=0 hides the legend and readout, ?grid=0 hides the floor grid.
(function () {
  "use strict";
  const cfg = pmsingMotion;
  const THREE = MeshCat.THREE;
  const options = new URLSearchParams(window.location.search);
  // meshcat's scene is z-up inside three.js's y-up world (the scene is rotated by -90° about x):
  // the camera lives in three.js's world, so pmsing's points are mapped there first.
  const toThree = (v) => new THREE.Vector3(v[0], v[2], -v[1]);
  const centre = toThree(cfg.lower.map((a, i) => 0.5 * (a + cfg.upper[i])));
  const half = cfg.upper.map((b, i) => 0.5 * (b - cfg.lower[i]));  // world x, y, z half-extents
  const MARGIN = 1.15;  // the motion's bounding box plus 15 % on each side fills the view

  function paneSize() {
    const pane = viewer.dom_element;
    return [pane.offsetWidth || window.innerWidth, pane.offsetHeight || window.innerHeight];
  }

  let camera;
  if (cfg.planar) {
    // Seen in its plane: looking down world -z, x to the right, y up; orthographic, nothing foreshortened.
    camera = new THREE.OrthographicCamera(-1, 1, 1, -1, 0.001, 1000);
    camera.up.copy(toThree([0, 1, 0]));
    const height = 10 * Math.max(half[0], half[1], 0.05);
    camera.position.copy(toThree([0.5 * (cfg.lower[0] + cfg.upper[0]), 0.5 * (cfg.lower[1] + cfg.upper[1]),
                                  cfg.upper[2] + height]));
  } else {
    // Obliquely from the front right and above, world z up.
    camera = new THREE.PerspectiveCamera(35, 1, 0.001, 1000);
    camera.up.copy(toThree([0, 0, 1]));
  }
  viewer.set_camera(camera);
  viewer.controls.target.copy(centre);

  function fit() {
    const [width, height] = paneSize();
    const aspect = width / Math.max(height, 1);
    if (cfg.planar) {
      const h = MARGIN * Math.max(half[1], half[0] / aspect, 0.025);
      camera.left = -h * aspect; camera.right = h * aspect; camera.top = h; camera.bottom = -h;
      camera.zoom = 1;
    } else {
      camera.aspect = aspect;
      const radius = MARGIN * Math.max(Math.hypot(...half), 0.025);
      const vertical = THREE.MathUtils.degToRad(camera.fov) / 2;
      const horizontal = Math.atan(Math.tan(vertical) * aspect);
      const distance = radius / Math.sin(Math.min(vertical, horizontal));
      const direction = toThree([1.0, 0.75, 0.6]).normalize();
      camera.position.copy(centre).addScaledVector(direction, distance);
    }
    camera.updateProjectionMatrix();
    viewer.renderer.setSize(width, height);
    viewer.controls.update();
    viewer.set_dirty();
  }
  // meshcat resizes its own camera on resize; pmsing's framing replaces it.
  viewer.set_3d_pane_size = function () { fit(); };
  window.addEventListener("resize", fit);
  fit();

  if (options.get("grid") === "0") {
    viewer.scene_tree.find(["Grid"]).set_property("visible", false);
  }

  // Overlays (path, trace, singular positions) stay visible through the robot's geometry.
  const overlays = viewer.scene_tree.find(["meshcat", "overlays"]);
  if (overlays && overlays.object) {
    overlays.object.traverse(o => {
      if (o.material) { o.material.depthTest = false; o.material.transparent = true; o.renderOrder = 10; }
    });
  }

  // Force colours: each actuator's moving part from blue (idle) through yellow to red (at its limit).
  function usageColour(u) {
    const x = Math.max(0, Math.min(1, u));
    const hue = (1 - x) * 0.62;  // 0.62 blue ... 0 red
    return new THREE.Color().setHSL(hue, 0.85, x >= 1 ? 0.42 : 0.5);
  }
  const forceObjects = (cfg.force_nodes || []).map(nodes => nodes.map(path => {
    const node = viewer.scene_tree.find(path.split("/").filter(p => p.length));
    return node ? node.object : null;
  }).filter(o => o));

  function colourFrame(frame) {
    if (!cfg.force_usage) return;
    const usage = cfg.force_usage[Math.min(frame, cfg.force_usage.length - 1)];
    forceObjects.forEach((objects, j) => {
      const colour = usageColour(usage[j]);
      objects.forEach(o => o.traverse(child => {
        if (child.material && child.material.color) child.material.color.copy(colour);
      }));
    });
  }

  // Legend and readout.
  if (options.get("legend") !== "0") {
    const box = document.createElement("div");
    box.id = "pmsing-legend";
    box.style.cssText = "position:absolute;left:12px;top:12px;padding:8px 12px;background:rgba(255,255,255,0.88);" +
      "border:1px solid #ccc;border-radius:6px;font:13px/1.5 system-ui,sans-serif;color:#222;pointer-events:none";
    const rows = cfg.legend.map(([label, colour, kind]) =>
      `<div><span style="display:inline-block;width:22px;height:${kind === "dot" ? 10 : 3}px;` +
      `${kind === "dot" ? "width:10px;border-radius:5px;margin:0 6px;" : "margin-right:6px;"}` +
      `background:${colour};vertical-align:middle"></span>${label}</div>`);
    rows.push(`<div style="color:#666">grid cell ${cfg.cell >= 1 ? cfg.cell + " m" : (cfg.cell * 100).toPrecision(2) + " cm"}</div>`);
    if (cfg.force_usage) {
      rows.push(`<div><span style="display:inline-block;width:60px;height:8px;margin-right:6px;vertical-align:middle;` +
        `background:linear-gradient(90deg,hsl(223,85%,50%),hsl(112,85%,50%),hsl(56,85%,50%),hsl(0,85%,42%))"></span>` +
        `actuator force / limit: 0 → 1</div>`);
    }
    const readout = document.createElement("div");
    readout.id = "pmsing-readout";
    readout.style.cssText = "margin-top:4px;font-variant-numeric:tabular-nums;font-weight:600";
    box.innerHTML = (cfg.title ? `<div style="font-weight:600">${cfg.title.replace(/[<>&]/g, "")}</div>` : "") + rows.join("");
    box.appendChild(readout);
    document.body.appendChild(box);

    const slow = cfg.speed < 1 ? `, shown ×${cfg.speed.toPrecision(2)} (slow motion)` : "";
    let lastFrame = -1;
    function update() {
      const actions = viewer.animator.actions;
      const clipTime = actions.length ? Math.max(...actions.map(a => a.time)) : 0;
      const frame = Math.max(0, Math.min(cfg.frame_t.length - 1, Math.round(clipTime * cfg.fps)));
      if (frame !== lastFrame) {
        lastFrame = frame;
        const t = cfg.frame_t[frame];
        readout.textContent = `t = ${t.toFixed(3)} s of ${cfg.duration.toFixed(3)} s` +
          (cfg.frame_s ? ` · s = ${cfg.frame_s[frame].toFixed(3)}` : "") + slow;
        colourFrame(frame);
        viewer.set_dirty();
      }
      requestAnimationFrame(update);
    }
    requestAnimationFrame(update);
  } else if (cfg.force_usage) {
    let lastFrame = -1;
    (function update() {
      const actions = viewer.animator.actions;
      const clipTime = actions.length ? Math.max(...actions.map(a => a.time)) : 0;
      const frame = Math.max(0, Math.min(cfg.force_usage.length - 1, Math.round(clipTime * cfg.fps)));
      if (frame !== lastFrame) { lastFrame = frame; colourFrame(frame); viewer.set_dirty(); }
      requestAnimationFrame(update);
    })();
  }
})();

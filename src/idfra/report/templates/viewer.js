// The report's 3-D viewer: one plan at a time, rotatable (OrbitControls), in millimetres.
// Plan frame (x, y, z up) maps to three.js (x, z, -y): three.js has y up.
(function () {
  "use strict";
  var BACKGROUND = 0xf4f5f7;
  var MISSING_COLOR = 0xe01010;
  var TABLE_MM = 600;
  var dataNode = document.getElementById("scene-data");
  var canvas = document.getElementById("viewer");
  if (!dataNode || !canvas) { return; }
  var data = JSON.parse(dataNode.textContent);
  var info = document.getElementById("scene-info");
  var select = document.getElementById("scene-select");

  var renderer;
  try {
    renderer = new THREE.WebGLRenderer({ canvas: canvas, antialias: true, preserveDrawingBuffer: true });
  } catch (err) {
    canvas.replaceWith(Object.assign(document.createElement("p"), {
      textContent: "This browser cannot draw WebGL, so the 3-D view is not available.",
    }));
    return;
  }
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  var scene = new THREE.Scene();
  scene.background = new THREE.Color(BACKGROUND);
  var camera = new THREE.PerspectiveCamera(40, 1, 1, 20000);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8a8a, 2.0));
  var sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(300, 600, 400);
  scene.add(sun);
  var grid = new THREE.GridHelper(TABLE_MM, 24, 0xb8bcc4, 0xdde0e5);
  scene.add(grid);
  var controls = new THREE.OrbitControls(camera, canvas);
  controls.addEventListener("change", draw);
  var group = null;

  function draw() { renderer.render(scene, camera); }

  function resize() {
    var width = canvas.clientWidth || canvas.width;
    var height = canvas.clientHeight || canvas.height;
    renderer.setSize(width, height, false);
    camera.aspect = width / height;
    camera.updateProjectionMatrix();
    draw();
  }

  function geometryOf(block) {
    var s = block.size;
    if (block.shape === "cylinder") {
      return new THREE.CylinderGeometry(s[0] / 2, s[0] / 2, s[2], 40);
    }
    return new THREE.BoxGeometry(s[0], s[2], s[1]);
  }

  function objectOf(block) {
    var geometry = geometryOf(block);
    var object;
    if (block.missing) {
      object = new THREE.LineSegments(
        new THREE.EdgesGeometry(geometry),
        new THREE.LineBasicMaterial({ color: MISSING_COLOR })
      );
    } else {
      var c = block.color;
      var mesh = new THREE.Mesh(geometry, new THREE.MeshStandardMaterial({
        color: new THREE.Color(c[0], c[1], c[2]), roughness: 0.7, metalness: 0.0,
      }));
      var edges = new THREE.LineSegments(
        new THREE.EdgesGeometry(geometry),
        new THREE.LineBasicMaterial({ color: 0x000000, transparent: true, opacity: 0.25 })
      );
      mesh.add(edges);
      object = mesh;
    }
    object.position.set(block.center[0], block.center[2], -block.center[1]);
    object.rotation.y = block.yaw * Math.PI / 180;
    object.name = block.name;
    return object;
  }

  function frame(box) {
    var size = box.getSize(new THREE.Vector3());
    var centre = box.getCenter(new THREE.Vector3());
    var radius = Math.max(size.length() / 2, 40);
    var distance = radius / Math.sin(camera.fov * Math.PI / 360) * 1.15;
    var direction = new THREE.Vector3(0.9, 0.7, 1.2).normalize();
    camera.position.copy(centre).addScaledVector(direction, distance);
    controls.target.copy(centre);
    controls.update();
  }

  function show(index) {
    var entry = data.scenes[index];
    if (!entry) { return; }
    if (group) {
      scene.remove(group);
      group.traverse(function (o) { if (o.geometry) { o.geometry.dispose(); } });
    }
    group = new THREE.Group();
    entry.blocks.forEach(function (block) { group.add(objectOf(block)); });
    scene.add(group);
    var missing = entry.blocks.filter(function (b) { return b.missing; }).length;
    if (info) {
      info.textContent = entry.blocks.length + " blocks" + (missing ? ", " + missing + " missing" : "");
    }
    if (select) { select.value = String(index); }
    if (entry.blocks.length) { frame(new THREE.Box3().setFromObject(group)); }
    else { frame(new THREE.Box3(new THREE.Vector3(-100, 0, -100), new THREE.Vector3(100, 50, 100))); }
    draw();
  }

  if (select) { select.addEventListener("change", function () { show(Number(select.value)); }); }
  document.querySelectorAll("button[data-scene]").forEach(function (button) {
    button.addEventListener("click", function () {
      show(Number(button.dataset.scene));
      canvas.scrollIntoView({ behavior: "instant", block: "center" });
    });
  });
  window.addEventListener("resize", resize);
  resize();
  show(data.default || 0);
})();

// The report's 3D viewer: the fused cloud, the mesh (GLB) and the cameras
// before/after refinement, from the JSON that `ento3d report` inlines in
// #ento3d-data. Bundled with three.js into one file by esbuild at build time.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';

function decodeBase64(text) {
  const binary = atob(text);
  const bytes = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; ++i) bytes[i] = binary.charCodeAt(i);
  return bytes;
}

function makeCloud(cloud) {
  const positions = new Float32Array(decodeBase64(cloud.positions).buffer);
  const colors = decodeBase64(cloud.colors);
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
  geometry.setAttribute('color', new THREE.BufferAttribute(colors, 3, true));
  const material = new THREE.PointsMaterial({ size: 2, sizeAttenuation: false,
                                              vertexColors: true });
  return new THREE.Points(geometry, material);
}

// Each camera: its centre and a short line along its viewing direction.
function makeCameras(cameras, color, length) {
  const points = [];
  for (const c of cameras) {
    points.push(c[0], c[1], c[2], c[0] + length * c[3], c[1] + length * c[4],
                c[2] + length * c[5]);
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position',
                        new THREE.BufferAttribute(new Float32Array(points), 3));
  const group = new THREE.Group();
  group.add(new THREE.LineSegments(geometry, new THREE.LineBasicMaterial({ color })));
  const centres = new THREE.BufferGeometry();
  centres.setAttribute('position', new THREE.BufferAttribute(
      new Float32Array(cameras.flatMap((c) => [c[0], c[1], c[2]])), 3));
  group.add(new THREE.Points(centres, new THREE.PointsMaterial(
      { color, size: 5, sizeAttenuation: false })));
  return group;
}

function frame(camera, controls, object) {
  const box = new THREE.Box3().setFromObject(object);
  if (box.isEmpty()) return;
  const centre = box.getCenter(new THREE.Vector3());
  const radius = Math.max(box.getSize(new THREE.Vector3()).length() / 2, 1e-3);
  camera.near = radius / 100;
  camera.far = radius * 100;
  camera.position.copy(centre).add(new THREE.Vector3(0.3, -1.6, 0.9).multiplyScalar(radius * 1.6));
  camera.up.set(0, 0, 1);
  camera.updateProjectionMatrix();
  controls.target.copy(centre);
  controls.update();
}

function start() {
  const status = document.getElementById('viewer-status');
  const canvas = document.getElementById('viewer-canvas');
  const data = JSON.parse(document.getElementById('ento3d-data').textContent);
  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({ canvas, antialias: true,
                                         preserveDrawingBuffer: true });
  } catch (error) {
    status.textContent = 'WebGL is not available in this browser: ' + error.message;
    return;
  }
  renderer.setPixelRatio(window.devicePixelRatio);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0x1d2024);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x404050, 2.0));
  const light = new THREE.DirectionalLight(0xffffff, 1.5);
  light.position.set(1, -1, 2);
  scene.add(light);
  const camera = new THREE.PerspectiveCamera(40, 1, 0.1, 1000);
  const controls = new OrbitControls(camera, canvas);
  const model = new THREE.Group();  // what the view is framed on
  scene.add(model);
  const layers = {};
  const parts = [];

  const render = () => renderer.render(scene, camera);
  const resize = () => {
    const width = canvas.clientWidth, height = canvas.clientHeight;
    renderer.setSize(width, height, false);
    camera.aspect = width / Math.max(height, 1);
    camera.updateProjectionMatrix();
    render();
  };
  const bind = (id, object) => {
    layers[id] = object;
    const box = document.getElementById(id);
    object.visible = box.checked;
    box.addEventListener('change', () => { object.visible = box.checked; render(); });
  };

  if (data.cloud && data.cloud.count > 0) {
    const cloud = makeCloud(data.cloud);
    model.add(cloud);
    bind('layer-cloud', cloud);
    parts.push(`${data.cloud.count} points`);
  }
  const cams = data.cameras || {};
  const scale = (() => {
    const all = (cams.before || []).concat(cams.after || []);
    let r = 0;
    for (const c of all) r = Math.max(r, Math.hypot(c[0], c[1], c[2]));
    return r > 0 ? r / 8 : 1;
  })();
  if (cams.before && cams.before.length) {
    const before = makeCameras(cams.before, 0x999999, scale);
    scene.add(before);
    bind('layer-before', before);
  }
  if (cams.after && cams.after.length) {
    const after = makeCameras(cams.after, 0xff5544, scale);
    scene.add(after);
    bind('layer-after', after);
  }
  const finish = () => {
    if (!layers['layer-mesh'] && layers['layer-cloud']) {
      document.getElementById('layer-cloud').checked = true;
      layers['layer-cloud'].visible = true;
    }
    frame(camera, controls, model.children.length ? model : scene);
    status.textContent = parts.join(', ') || 'nothing to show';
    resize();
    document.body.dataset.viewerReady = 'true';
  };
  controls.addEventListener('change', render);
  window.addEventListener('resize', resize);
  if (data.mesh_glb) {
    new GLTFLoader().parse(decodeBase64(data.mesh_glb).buffer, '', (gltf) => {
      gltf.scene.traverse((node) => {
        if (node.isMesh) {
          node.material.side = THREE.DoubleSide;
          if (node.geometry.attributes.color) node.material.vertexColors = true;
        }
      });
      // glTF is in metres: ento3d's GLB keeps millimetre vertices under a
      // node scaled by 0.001, and the scene here is in millimetres.
      gltf.scene.scale.multiplyScalar(1000);
      model.add(gltf.scene);
      bind('layer-mesh', gltf.scene);
      parts.push('mesh');
      finish();
    }, (error) => {
      status.textContent = 'mesh.glb could not be read: ' + error;
      finish();
    });
  } else {
    finish();
  }
}

start();

// Checks a crowd glTF export with the readers people use:
//   node check.mjs EXPORT.glb WORLD.json [TOLERANCE]
// 1. The Khronos glTF validator: no errors and no warnings.
// 2. three.js: GLTFLoader loads it, an AnimationMixer plays its animation, and at every frame
//    of WORLD.json (what `crowd export --world-json` wrote) and halfway between frames, each
//    listed agent's joint world matrices match crowd's within TOLERANCE x (1 + |p|) (p: the
//    joint's position; 1e-4 unless given, e.g. for an export made with --reduce). Halfway, crowd's matrices are interpolated as glTF says (lerp and
//    slerp of the neighbouring frames' local transforms): what the file promises.
// Exits 1 if any check fails.
import fs from 'node:fs';
import validator from 'gltf-validator';
import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';

const [exportPath, worldPath, toleranceArg] = process.argv.slice(2);
const tolerance = toleranceArg === undefined ? 1e-4 : Number(toleranceArg);
if (!exportPath || !worldPath) {
  console.error('usage: node check.mjs EXPORT.glb WORLD.json');
  process.exit(2);
}
const bytes = new Uint8Array(fs.readFileSync(exportPath));
let failed = false;

const report = await validator.validateBytes(bytes, { maxIssues: 20 });
const { numErrors, numWarnings, numInfos, numHints } = report.issues;
console.log(`validator   ${numErrors} errors, ${numWarnings} warnings, ${numInfos} infos, ${numHints} hints`);
for (const m of report.issues.messages) console.log(`            ${m.code} ${m.pointer ?? ''}: ${m.message}`);
if (numErrors > 0 || numWarnings > 0) failed = true;

// Node has no image decoder for the loader: textures load as empty ones (the check is of
// nodes and motion, not of pixels; the validator has read the images).
const loader = new GLTFLoader().register(() => ({
  name: 'crowd_no_images',
  loadTexture: () => Promise.resolve(new THREE.Texture()),
}));
const gltf = await new Promise((resolve, reject) => loader.parse(bytes.buffer, '', resolve, reject));
const world = JSON.parse(fs.readFileSync(worldPath, 'utf8'));
// The loader's objects by glTF node index.
const byNode = new Map();
gltf.scene.traverse((o) => {
  const a = gltf.parser.associations.get(o);
  if (a && a.nodes !== undefined) byNode.set(a.nodes, o);
});
const nodeNames = gltf.parser.json.nodes.map((n) => n.name);
const jointNodes = world.agents.map((agent) =>
  world.joints.map((joint) => {
    const index = nodeNames.indexOf(`agent ${agent} ${joint}`);
    if (index < 0) throw new Error(`no node 'agent ${agent} ${joint}'`);
    return byNode.get(index);
  }));
const mixer = new THREE.AnimationMixer(gltf.scene);
const clip = gltf.animations[0];
// Played once and held at its end, so that the last frame's time is the last frame, not the
// first one again.
const action = mixer.clipAction(clip);
action.setLoop(THREE.LoopOnce, 1);
action.clampWhenFinished = true;
action.play();

// Crowd's world matrices of one agent halfway between two frames, interpolated as glTF says.
function halfway(a, b, parents) {
  const locals = (frame) => frame.map((m, j) => {
    const world = new THREE.Matrix4().fromArray(m);
    if (parents[j] < 0) return world;
    return new THREE.Matrix4().fromArray(frame[parents[j]]).invert().multiply(world);
  });
  const [la, lb] = [locals(a), locals(b)];
  const out = [];
  la.forEach((ma, j) => {
    const [ta, ra, sa] = [new THREE.Vector3(), new THREE.Quaternion(), new THREE.Vector3()];
    const [tb, rb, sb] = [new THREE.Vector3(), new THREE.Quaternion(), new THREE.Vector3()];
    ma.decompose(ta, ra, sa);
    lb[j].decompose(tb, rb, sb);
    const local = new THREE.Matrix4().compose(ta.lerp(tb, 0.5), ra.slerp(rb, 0.5), sa);
    out.push(parents[j] < 0 ? local : out[parents[j]].clone().multiply(local));
  });
  return out.map((m) => m.toArray());
}

const parents = world.joints.map((name) => {
  const parent = jointNodes[0][world.joints.indexOf(name)].parent;
  return jointNodes[0].indexOf(parent);
});
function compare(time, expected) {
  mixer.setTime(time);
  gltf.scene.updateMatrixWorld(true);
  let worst = 0;
  expected.forEach((joints, a) => joints.forEach((m, j) => {
    const got = jointNodes[a][j].matrixWorld.elements;
    const scale = 1 + Math.hypot(m[12], m[13], m[14]);
    for (let k = 0; k < 16; k++) worst = Math.max(worst, Math.abs(got[k] - m[k]) / scale);
    moved = Math.max(moved, Math.hypot(got[12] - m[12], got[13] - m[13], got[14] - m[14]));
  }));
  return worst;
}
let moved = 0;
let onFrames = 0;
let between = 0;
world.frames.forEach((frame, f) => {
  onFrames = Math.max(onFrames, compare(frame.time, frame.agents));
  const next = world.frames[f + 1];
  if (next) {
    const expected = frame.agents.map((joints, a) => halfway(joints, next.agents[a], parents));
    between = Math.max(between, compare((frame.time + next.time) / 2, expected));
  }
});
const ok = (e) => (e <= tolerance ? 'ok' : 'FAILED');
console.log(`three.js    ${world.agents.length} agents x ${world.joints.length} joints x ${world.frames.length} frames: worst ${onFrames.toExponential(2)} x (1 + |p|) on frames (${ok(onFrames)}), ${between.toExponential(2)} halfway (${ok(between)}); joints within ${moved.toExponential(2)} m`);
if (onFrames > tolerance || between > tolerance) failed = true;
process.exit(failed ? 1 : 0);

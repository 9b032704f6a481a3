# Quick start: `make demo` runs the main job on the default crowd; `make test` runs every test.
CARGO ?= cargo

.PHONY: demo test deps test-deps pedpy-check export-check ray-deps ray-check blender-check

deps:
	@bash scripts/vulkan-deps.sh

# The tests also encode video: ffmpeg as well.
test-deps:
	@bash scripts/vulkan-deps.sh --with-ffmpeg

# The plaza scenario: 1000 people with places to go, strolling to running, avoiding each other
# and the obstacles, 3 s at 30 fps, 1280x720: out/frame_*.png and out/crowd.gif.
demo: deps
	$(CARGO) build --release
	./target/release/crowd render --scenario plaza --distance 40 --height 22

# The GPU tests run on whatever Vulkan device there is (lavapipe in CI) with validation on;
# no device fails them. The last line checks a 10k crowd and names the device it ran on.
test: test-deps
	$(CARGO) test --release
	./target/release/crowd verify --humans 10000 --validation

# crowd's measures against PedPy's (density in an area, flow across a line), on a measured
# corridor: PedPy goes into a virtual environment here (.venv-pedpy) from PyPI.
PEDPY_RUN := out/pedpy
pedpy-check: deps
	$(CARGO) build --release
	@test -x .venv-pedpy/bin/python || python3 -m venv .venv-pedpy
	@.venv-pedpy/bin/python -c "import pedpy" 2>/dev/null || .venv-pedpy/bin/pip install -q pedpy
	./target/release/crowd simulate tests/data/measured-corridor.scenario.xml \
		--trajectories $(PEDPY_RUN)/t.txt --metrics $(PEDPY_RUN)/m.json
	.venv-pedpy/bin/python scripts/pedpy_check.py tests/data/measured-corridor.scenario.xml \
		$(PEDPY_RUN)/t.txt $(PEDPY_RUN)/m.json

# crowd's exports against the readers people use. glTF: the Khronos glTF validator and three.js
# (GLTFLoader and AnimationMixer), from npm into scripts/gltf-check/node_modules. USD: Pixar's
# usd-core (its validators, UsdSkel), from PyPI into .venv-usd. The plaza (scenario, walls,
# ground), a clip crowd (agents of different sizes) and a skinned, textured CesiumMan crowd
# are exported to both, and the listed
# agents' joint world matrices in each reader must match crowd's on every frame and halfway
# between frames.
EXPORT_RUN := out/export-check
USD_CORE := usd-core==26.11
export-check:
	$(CARGO) build --release
	@command -v npm >/dev/null || { echo "npm is missing: apt-get install nodejs npm"; exit 1; }
	@test -d scripts/gltf-check/node_modules/three || (cd scripts/gltf-check && npm ci --no-audit --no-fund)
	@test -x .venv-usd/bin/python || python3 -m venv .venv-usd
	@.venv-usd/bin/python -c "import pxr.UsdSkel" 2>/dev/null || .venv-usd/bin/pip install -q $(USD_CORE)
	./target/release/crowd export --scenario plaza --frames 0..90 --out $(EXPORT_RUN)/plaza.glb \
		--world-json $(EXPORT_RUN)/plaza-world.json --world-agents 0,17,500,999
	node scripts/gltf-check/check.mjs $(EXPORT_RUN)/plaza.glb $(EXPORT_RUN)/plaza-world.json
	./target/release/crowd export --scenario plaza --frames 0..90 --reduce 1e-3 --out $(EXPORT_RUN)/plaza-reduced.glb
	node scripts/gltf-check/check.mjs $(EXPORT_RUN)/plaza-reduced.glb $(EXPORT_RUN)/plaza-world.json 2e-3
	./target/release/crowd export --scenario plaza --frames 0..90 --out $(EXPORT_RUN)/plaza.usda
	.venv-usd/bin/python scripts/usd_check.py $(EXPORT_RUN)/plaza.usda $(EXPORT_RUN)/plaza-world.json
	./target/release/crowd export --humans 200 --frames 0..60 --out $(EXPORT_RUN)/clips.glb \
		--world-json $(EXPORT_RUN)/clips-world.json --world-agents 0,1,199
	node scripts/gltf-check/check.mjs $(EXPORT_RUN)/clips.glb $(EXPORT_RUN)/clips-world.json
	./target/release/crowd export --humans 200 --frames 0..60 --out $(EXPORT_RUN)/clips.usda
	.venv-usd/bin/python scripts/usd_check.py $(EXPORT_RUN)/clips.usda $(EXPORT_RUN)/clips-world.json
	./target/release/crowd export --clip tests/data/gltf/CesiumMan.glb --humans 20 --frames 0..60 \
		--out $(EXPORT_RUN)/cesium.glb --world-json $(EXPORT_RUN)/cesium-world.json --world-agents 0,7,19
	node scripts/gltf-check/check.mjs $(EXPORT_RUN)/cesium.glb $(EXPORT_RUN)/cesium-world.json
	./target/release/crowd export --clip tests/data/gltf/CesiumMan.glb --humans 20 --frames 0..60 \
		--out $(EXPORT_RUN)/cesium.usda
	.venv-usd/bin/python scripts/usd_check.py $(EXPORT_RUN)/cesium.usda $(EXPORT_RUN)/cesium-world.json

# python/crowd_ray.py on a local Ray instance of 2 CPUs (Ray from PyPI into .venv-ray): a
# recorded run's 120 frames in 4 chunks are the same bytes as one render's, GIF too, and the
# chunks' videos join into one of 120 frames (ffmpeg, as make test-deps installs); a 6-run
# bottleneck sweep's CSV rows are the metrics of 6 separate crowd simulate runs.
ray-check: test-deps ray-deps
	$(CARGO) build --release
	.venv-ray/bin/python python/check_crowd_ray.py

# Ray for python/crowd_ray.py, into .venv-ray (python/requirements.txt), and crowd built.
ray-deps:
	$(CARGO) build --release
	@test -x .venv-ray/bin/python || python3 -m venv .venv-ray
	@.venv-ray/bin/python -c "import ray" 2>/dev/null || .venv-ray/bin/pip install -q -r python/requirements.txt

# The plaza's .glb in Blender (Debian's blender 3.4, headless, installed with apt-get here):
# joint positions against crowd's at three frames, and a Cycles render of the last frame.
blender-check: export-check
	@command -v blender >/dev/null || { echo "blender is missing: apt-get install blender python3-numpy"; exit 1; }
	blender -b --python-exit-code 1 --python scripts/blender_check.py -- \
		$(EXPORT_RUN)/plaza.glb $(EXPORT_RUN)/plaza-world.json 89 $(EXPORT_RUN)/plaza-blender.png

# Quick start: `make demo` runs the main job on the default crowd; `make test` runs every test.
CARGO ?= cargo

.PHONY: demo test deps pedpy-check

deps:
	@bash scripts/vulkan-deps.sh

# The plaza scenario: 1000 people with places to go, strolling to running, avoiding each other
# and the obstacles, 3 s at 30 fps, 1280x720: out/frame_*.png and out/crowd.gif.
demo: deps
	$(CARGO) build --release
	./target/release/crowd render --scenario plaza --distance 40 --height 22

# The GPU tests run on whatever Vulkan device there is (lavapipe in CI) with validation on;
# no device fails them. The last line checks a 10k crowd and names the device it ran on.
test: deps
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

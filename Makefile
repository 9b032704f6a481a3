# Quick start: `make demo` runs the main job on the default crowd; `make test` runs every test.
CARGO ?= cargo

.PHONY: demo test deps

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

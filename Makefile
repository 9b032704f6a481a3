# Quick start: `make demo` runs the main job on the default crowd; `make test` runs every test.
CARGO ?= cargo

.PHONY: demo test deps

deps:
	@bash scripts/vulkan-deps.sh

# 1000 humans on the speed wave (standing, walking, running, changing), 3 s at 30 fps,
# 1280x720: out/frame_*.png and out/crowd.gif.
demo: deps
	$(CARGO) build --release
	./target/release/crowd render --speeds wave

# The GPU tests run on whatever Vulkan device there is (lavapipe in CI) with validation on;
# no device fails them. The last line checks a 10k crowd and names the device it ran on.
test: deps
	$(CARGO) test --release
	./target/release/crowd verify --humans 10000 --validation

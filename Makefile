# Quick start: `make demo` runs the main job on the default crowd; `make test` runs every test.
CARGO ?= cargo
CLIP ?= keyframes/walk.clip.xml

.PHONY: demo test deps

deps:
	@bash scripts/vulkan-deps.sh

demo: deps
	$(CARGO) build --release
	./target/release/crowd inspect $(CLIP)
	./target/release/crowd poses $(CLIP) --times 0,0.1,0.5

# The GPU tests run on whatever Vulkan device there is (lavapipe in CI) with validation on;
# no device fails them. The last line checks a 10k crowd and names the device it ran on.
test: deps
	$(CARGO) test --release
	./target/release/crowd verify --humans 10000 --validation

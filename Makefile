# The front door. `make test` and `make validate` each do their own set-up:
# missing Debian packages (installed with apt-get when run as root), configure, build.

BUILD_DIR ?= build
JOBS ?= $(shell nproc 2>/dev/null || echo 2)

# Everything shadecheck needs from Debian 12, in one list. openimageio-tools is
# needed to configure: Debian's OpenImageIO CMake package imports iconvert,
# idiff, ... as targets and fails when those files are missing (apt-get with
# --no-install-recommends leaves them out). Likewise eslint only recommends the
# modules its default output needs (node-chalk, ...), without which it cannot run.
# libopenexr-dev and libpng-dev: EXR and PNG without OpenImageIO
# (util/image_file.cpp). libembree-dev: only bench/raytrace_bench, which
# measures the ray tracer against Embree. The EGL and GL packages: the GL
# reference's worker (reference/gl_worker.cpp, Mesa llvmpipe, headless).
PACKAGES := cmake ninja-build g++ pkg-config \
  libopenimageio-dev openimageio-tools libopenexr-dev libpng-dev libeigen3-dev catch2 \
  nlohmann-json3-dev libcli11-dev \
  libtinyobjloader-dev libfmt-dev libtbb-dev povray blender libssl-dev chromium \
  clang-14 libfuzzer-14-dev clang-format-14 eslint node-chalk node-js-yaml node-strip-ansi \
  node-text-table python3-cssutils libembree-dev \
  libegl-dev libopengl-dev libegl-mesa0 libgl1-mesa-dri

.PHONY: all deps configure build test validate bench clean dev-test format fuzz

all: build

deps:
	@missing=""; for p in $(PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = 0 ]; then \
	    echo "shadecheck: installing missing Debian packages:$$missing"; \
	    export DEBIAN_FRONTEND=noninteractive; \
	    apt-get update -q && apt-get install -y -q --no-install-recommends $$missing || exit 1; \
	  else \
	    echo "shadecheck: missing Debian packages. Run as root:"; \
	    echo "  apt-get update && apt-get install -y --no-install-recommends$$missing"; \
	    exit 1; \
	  fi; \
	fi

configure: deps
	@cmake --preset release >/dev/null

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

# The last line counts the skipped tests (each says why above; a test skips
# only with SHADECHECK_ALLOW_SKIP=1, otherwise a missing renderer fails it).
test: build
	@cd $(BUILD_DIR) && status=0; \
	  ctest --output-on-failure -j $(JOBS) --output-junit ctest-junit.xml || status=$$?; \
	  skipped=$$(grep -o 'skipped="[0-9]*"' ctest-junit.xml 2>/dev/null | head -n 1 | tr -dc 0-9); \
	  echo "shadecheck: $${skipped:-unknown} tests skipped"; exit $$status

# Only the shadecheck command is needed (not the tests or benchmarks). Exit 2
# (a comparison failed) fails make; report/index.html says where and why.
validate: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS) --target shadecheck
	./$(BUILD_DIR)/shadecheck validate --out report

# The libFuzzer targets of fuzz/ (a clang-14 build of its own in build-fuzz),
# FUZZ_SECONDS each after the regression inputs; fails on any finding.
FUZZ_SECONDS ?= 120
fuzz: deps
	sh fuzz/run.sh $(CURDIR)/build-fuzz $(FUZZ_SECONDS)

bench: build
	./$(BUILD_DIR)/bench/raster_bench

dev-test: deps
	cmake --preset dev >/dev/null && cmake --build build-dev -j $(JOBS) && \
	  cd build-dev && ctest --output-on-failure -j $(JOBS)

format:
	find util scene renderer exporters reference compare validate cli tests bench fuzz examples \
	  \( -name '*.cpp' -o -name '*.h' \) 2>/dev/null | xargs clang-format-14 -i

clean:
	rm -rf $(BUILD_DIR) build-dev report

# The two commands of the README, and what they need. The Python environment (drake, mujoco,
# torch, pinned in python/requirements.txt) is created once by python/setup_env.sh and must
# exist before cargo runs: tch's build links the torch wheel (LIBTORCH_USE_PYTORCH) and pyo3
# links that interpreter's libpython.
PYTHON := $(shell python/setup_env.sh)
ifeq ($(PYTHON),)
$(error the Python environment could not be created; the message above names pip's log)
endif
export PYO3_PYTHON := $(PYTHON)
export LIBTORCH_USE_PYTORCH := 1
# The environment's bin/ first: tch's build asks `python` for torch, osqp's build needs cmake.
export PATH := $(dir $(PYTHON)):$(PATH)

LEGIBLE := target/release/legible

.PHONY: build study test bench
build:
	cargo build --release

# Until `legible study` exists (issue 6), the main job is the foundation end to end.
study: build
	$(LEGIBLE) doctor
	$(LEGIBLE) scene check studies/scenes/block_reach.xml
	$(LEGIBLE) scene show studies/scenes/block_reach.xml --out runs/block_reach/scene

test:
	cargo test --release
	$(PYTHON) -m pytest python -q

bench:
	cargo bench --bench engine

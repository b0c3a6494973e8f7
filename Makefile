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

.PHONY: build study kitchen paper test test-golden bench
build:
	cargo build --release

study: build
	$(LEGIBLE) doctor
	$(LEGIBLE) study studies/block_reach.toml

# The second task (selective interaction, Easy / Medium / Hard): runs/kitchen/full.
kitchen: build
	$(LEGIBLE) doctor
	$(LEGIBLE) study studies/kitchen.toml

# The whole paper: both tasks, both sweeps, the combined report, published into figures/ and
# paper/ (runs/block_reach/full, runs/kitchen/full); the time of every stage at the end.
# Resumable: run it again after a kill and it continues.
paper: build
	$(LEGIBLE) doctor
	$(LEGIBLE) paper

# Every target runs and reports (--no-fail-fast; pytest after cargo whatever cargo found); the
# exit status is non-zero when anything failed.
test:
	@status=0; \
	cargo test --release --no-fail-fast || status=1; \
	$(PYTHON) -m pytest python -q || status=1; \
	if [ $$status -ne 0 ]; then echo "make test: some tests failed (see above)"; fi; \
	exit $$status

# The golden tests under every ATEN_CPU_CAPABILITY this CPU offers, with 1 and 2 threads.
test-golden: build
	tests/golden_matrix.sh

bench:
	cargo bench --bench engine

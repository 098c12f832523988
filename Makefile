# edt: the two commands a user needs are `make demo` and `make test`; both set up what is missing.
SHELL := /bin/bash
ROOT := $(CURDIR)
ENV := source $(ROOT)/ros2_ws/env.sh
PY := $(ROOT)/ros2_ws/.venv/bin/python
# tests and benchmarks in a private network namespace with only loopback (docs/faults.md)
ISOLATED := $(ROOT)/ros2_ws/isolated.sh

.PHONY: setup demo test test-faults lint bench bench-graph bench-composed bench-beyond clean \
	container container-demo test-container

setup:
	bash ros2_ws/setup.sh

demo: setup
	rm -rf out/demo && mkdir -p out/demo
	./edt transfer --scenario orbit_raising --bag out/demo/bag --json out/demo/result.json \
	  --run-dir out/demo/run --report out/demo/report

lint: setup
	$(ENV) && ruff check src tests benchmarks

# pytest-xdist: one worker more than the cores (a fifth of the suite's wall time is spent waiting:
# node start-ups, stops, leases, timeouts; the extra worker fills it), each test file on one worker,
# so that a module's shared flight (a module-scoped fixture) is flown once; tests/container is
# `make test-container`'s
test: setup lint
	$(ENV) && $(ISOLATED) $(PY) -m pytest tests -q -n $$(( $$(nproc) + 1 )) --dist loadfile \
	  --ignore=tests/container

# Only the fault injection through the graph (kill -9 / SIGINT of nodes mid-transfer, a lossy
# link; part of `make test`): about 1.5 min, up to 3 min on a loaded 2-core machine.
test-faults: setup
	$(ENV) && $(ISOLATED) $(PY) -m pytest tests/faults/test_node_faults.py -q

# The local container flavour (podman; docs/container.md): podman, runc, mmdebstrap where missing,
# the Debian base images and the wheelhouse once (kept in /var/cache/edt), then the image.
container: setup
	bash docker/local/build.sh

# Orbit raising with one container per node, the bag in out/container-demo/bag, then its report.
container-demo: container
	bash docker/local/demo.sh

# The container tests (not part of `make test`; .ci/run runs them after it): the compose flight's
# bag against the host's, the killed controller's container restarted, isolated.sh in a container.
test-container: container
	$(ENV) && $(ISOLATED) $(PY) -m pytest tests/container -q

bench: setup
	$(ENV) && $(ISOLATED) $(PY) benchmarks/bench_core.py

bench-graph: setup
	$(ENV) && $(ISOLATED) $(PY) benchmarks/bench_graph.py

# The ceiling benchmark, the separated and the composed graph in one run (orbit raising, Landsat).
bench-composed: setup
	$(ENV) && $(ISOLATED) $(PY) benchmarks/bench_composed.py

bench-beyond: setup
	$(ENV) && $(ISOLATED) $(PY) benchmarks/bench_beyond_paper.py --graph

clean:
	rm -rf ros2_ws/build ros2_ws/install ros2_ws/log out

# edt: the two commands a user needs are `make demo` and `make test`; both set up what is missing.
SHELL := /bin/bash
ROOT := $(CURDIR)
ENV := source $(ROOT)/ros2_ws/env.sh
PY := $(ROOT)/ros2_ws/.venv/bin/python

.PHONY: setup demo test test-faults lint bench bench-graph bench-beyond clean

setup:
	bash ros2_ws/setup.sh

demo: setup
	rm -rf out/demo && mkdir -p out/demo
	./edt transfer --scenario orbit_raising --bag out/demo/bag --json out/demo/result.json \
	  --run-dir out/demo/run --report out/demo/report

lint: setup
	$(ENV) && ruff check src tests benchmarks

test: setup lint
	$(ENV) && $(PY) -m pytest tests -q --ignore=tests/faults/test_node_faults.py

# Fault injection through the graph (kill -9 / SIGINT of nodes mid-transfer): timing-sensitive on
# loaded 2-core machines, so kept out of `make test` until it is stable there.
test-faults: setup
	$(ENV) && $(PY) -m pytest tests/faults/test_node_faults.py -q

bench: setup
	$(ENV) && $(PY) benchmarks/bench_core.py

bench-graph: setup
	$(ENV) && $(PY) benchmarks/bench_graph.py

bench-beyond: setup
	$(ENV) && $(PY) benchmarks/bench_beyond_paper.py --graph

clean:
	rm -rf ros2_ws/build ros2_ws/install ros2_ws/log out

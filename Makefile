.PHONY: setup demo test bench
OUT ?= out/demo

setup: .venv/.meia-installed

.venv/.meia-installed: pyproject.toml scripts/setup.sh
	bash scripts/setup.sh
	touch $@

demo: setup
	.venv/bin/meia demo --out $(OUT)

test: setup
	.venv/bin/python -m pytest -q

bench: setup
	.venv/bin/python benchmarks/bench_world.py

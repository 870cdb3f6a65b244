.PHONY: setup setup-test demo test bench
OUT ?= out/demo

setup: .venv/.meia-installed

.venv/.meia-installed: pyproject.toml scripts/setup.sh
	bash scripts/setup.sh
	touch $@

# test-only system packages (chromium for the report screenshot test); the demo does not need them
setup-test: setup
	bash scripts/setup.sh test

demo: setup
	.venv/bin/meia demo --out $(OUT)

test: setup-test
	.venv/bin/python -m pytest -q --durations=15

bench: setup
	.venv/bin/python benchmarks/bench_world.py

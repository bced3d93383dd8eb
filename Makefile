# The two commands a newcomer runs: `make demo` and `make test`. Everything else is for developers.
SHELL := /bin/bash
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
# The local CPU build; any other torch version pulls several GB of CUDA.
TORCH ?= torch==2.13.0
# Flags of notebook cells to run besides the plain ones: `cuda` where a GPU is present.
CUDA_FLAG = $(shell $(BIN)/python -c "import torch; print('cuda' if torch.cuda.is_available() else '')" 2>/dev/null)

.PHONY: demo test test-slow sync nbtest pytest bench research research-seeds research-scaling docs readme clean

$(BIN)/.installed: settings.ini setup.py
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip wheel 'setuptools>=64'
	$(BIN)/python -m pip install -q $(TORCH)
	$(BIN)/python -m pip install -q -e '.[dev]'
	touch $@

venv: $(BIN)/.installed

## make demo: the main job on the embedded default world.
demo: $(BIN)/.installed
	$(BIN)/rupr_reproduce --profile quick --out runs/demo

## make test: notebooks clean and in sync with the package, notebook tests, pytest.
test: $(BIN)/.installed sync nbtest pytest

sync: $(BIN)/.installed
	@before="$$(git status --porcelain)"; \
	$(BIN)/nbdev_clean && $(BIN)/nbdev_export; \
	after="$$(git status --porcelain)"; \
	if [ "$$before" != "$$after" ]; then \
	  echo "nbdev_clean + nbdev_export changed files: notebooks and package are out of sync:"; \
	  diff <(echo "$$before") <(echo "$$after"); exit 1; fi; \
	echo "notebooks clean and in sync with the package"

nbtest: $(BIN)/.installed
	$(BIN)/nbdev_test --n_workers 2 --timing $(if $(CUDA_FLAG),--flags "$(CUDA_FLAG)")

pytest: $(BIN)/.installed chromium
	$(BIN)/python -m pytest -q tests/

## make test-slow: also the `#| slow` cells (minutes).
test-slow: $(BIN)/.installed sync
	$(BIN)/nbdev_test --n_workers 2 --timing --flags "slow $(CUDA_FLAG)"
	$(BIN)/python -m pytest -q tests/

## make bench: the speed benchmarks of bench/, each printing its table (minutes).
RESEARCH_BENCH := bench/bench_calibration.py bench/bench_ablations.py bench/bench_turns.py
bench: $(BIN)/.installed
	@for f in $(filter-out $(RESEARCH_BENCH),$(wildcard bench/bench_*.py)); do echo "== $$f"; $(BIN)/python $$f || exit 1; done

## make research: the world's calibration and the encoder's ablations, rewriting nbs/results/ (hours on a CPU),
## then research-seeds and research-scaling.
research: $(BIN)/.installed research-seeds research-scaling
	@for f in $(RESEARCH_BENCH); do echo "== $$f"; $(BIN)/python $$f || exit 1; done

## make research-seeds: every variant trained on 3 seeds and every baseline, on the default world of each world seed
## (0 and 1), each published into nbs/results/seeds-world<S> when it finishes (hours on a CPU). Resumable: a finished
## training or embedding is reused, an interrupted one resumed; a world's tables are published only when complete.
RESEARCH_WORLDS ?= 0 1
RESEARCH_TRAIN_SEEDS ?= 3
RESEARCH_OUT ?= runs/research
RESEARCH_PUBLISH ?= nbs/results/seeds-world
research-seeds: $(BIN)/.installed
	@for w in $(RESEARCH_WORLDS); do echo "== world seed $$w"; \
	  $(BIN)/rupr_reproduce --profile quick --world-seed $$w --train-seeds $(RESEARCH_TRAIN_SEEDS) --quiet \
	    --out $(RESEARCH_OUT)/world-seed$$w --publish $(RESEARCH_PUBLISH)$$w $(RESEARCH_ARGS) || exit 1; done

## make research-scaling: the scaling study (the scaling chapter) on the worlds research-seeds made, each extended to
## 40 training forays: vTR2 and vT on 2 to 40 forays at 64 and 96 px, one thread a point, into nbs/results/scaling
## (about an hour a world on one core). Resumable: a point whose result file exists is skipped.
SCALING_SIZES ?= 64,96
research-scaling: $(BIN)/.installed
	@for w in $(RESEARCH_WORLDS); do d=$(RESEARCH_OUT)/world-seed$$w/$$([ $$w = 0 ] && echo world || echo world-seed$$w); \
	  test -f $$d/split.json || { echo "$$d: no world there (make research-seeds generates it)"; exit 1; }; \
	  $(BIN)/python bench/bench_scaling.py --world $$w:$$d --extend $$w:40 --worlds $$w --sizes $(SCALING_SIZES) \
	    --out nbs/results/scaling --work $(RESEARCH_OUT)/scaling-w$$w || exit 1; done

## make docs: the documentation site, offline, in docs/_site (nbdev's processors + nbconvert; no Quarto).
## A notebook on which nbdev's exec_show_docs fails is built from its stored show_doc outputs, with a warning.
docs: $(BIN)/.installed
	$(BIN)/python docs/build.py site --keep-going

## make readme: README.md from nbs/index.ipynb.
readme: $(BIN)/.installed
	$(BIN)/python docs/build.py readme

## make chromium: Debian's chromium and chromium-driver, for tests/test_docs.py (runs apt-get as root).
.PHONY: chromium
chromium:
	@if [ -x /usr/bin/chromium ] && [ -x /usr/bin/chromedriver ]; then echo "chromium: $$(/usr/bin/chromium --version 2>/dev/null)"; \
	else apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends chromium chromium-driver; fi

clean:
	rm -rf _proc _docs docs/_site build dist *.egg-info

# The two commands a newcomer runs: `make demo` and `make test`. Everything else is for developers.
SHELL := /bin/bash
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
# The local CPU build; any other torch version pulls several GB of CUDA.
TORCH ?= torch==2.13.0
# Flags of notebook cells to run besides the plain ones: `cuda` where a GPU is present.
CUDA_FLAG = $(shell $(BIN)/python -c "import torch; print('cuda' if torch.cuda.is_available() else '')" 2>/dev/null)

.PHONY: demo test test-slow sync nbtest pytest bench research research-seeds research-long research-scaling research-options docs readme clean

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
## then research-seeds, research-long, research-scaling and research-options.
research: $(BIN)/.installed research-seeds research-long research-scaling research-options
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

## make research-long: the long profile (quick's settings on the default world grown to 40 training forays) on each
## world seed, sequences of 10 scans scored on every pair, published into nbs/results/long-world<S> (about an hour a
## world on 2 cores). Resumable: a grown world, a finished training or embedding is reused.
LONG_PUBLISH ?= nbs/results/long-world
research-long: $(BIN)/.installed
	@for w in $(RESEARCH_WORLDS); do echo "== world seed $$w"; \
	  $(BIN)/rupr_reproduce --profile long --world-seed $$w --seq 10 --quiet \
	    --out $(RESEARCH_OUT)/long-world$$w --publish $(LONG_PUBLISH)$$w $(RESEARCH_ARGS) || exit 1; done

## make research-scaling: the scaling study (the scaling chapter) on the worlds research-long made (40 training
## forays): vTR2 and vT on 2 to 40 forays at 64 and 96 px, one thread a point, into nbs/results/scaling
## (about an hour a world on one core). Resumable: a point whose result file exists is skipped.
SCALING_SIZES ?= 64,96
research-scaling: $(BIN)/.installed
	@for w in $(RESEARCH_WORLDS); do d=$(RESEARCH_OUT)/long-world$$w/$$([ $$w = 0 ] && echo world || echo world-seed$$w); \
	  test -f $$d/split.json || { echo "$$d: no world there (make research-long generates it)"; exit 1; }; \
	  $(BIN)/python bench/bench_scaling.py --world $$w:$$d --worlds $$w --sizes $(SCALING_SIZES) \
	    --out nbs/results/scaling --work $(RESEARCH_OUT)/scaling-w$$w || exit 1; done

## make research-options: what else helps the long profile's vTR2 (bench/bench_options.py): its trunk, whitening and
## half-turn readings and four trainings with one setting changed, on every pair of each long world, into
## nbs/results/options (about 45 minutes a world on one core). Resumable: finished trainings are skipped.
OPTIONS ?= --train shift4:shift=4 --train positive_offset4:positive_offset=4 --train queue256:queue=256 \
	--train variance10:variance_weight=10
research-options: $(BIN)/.installed
	@for w in $(RESEARCH_WORLDS); do \
	  $(BIN)/python bench/bench_options.py --experiment $(RESEARCH_OUT)/long-world$$w $(OPTIONS) \
	    --result nbs/results/options/world$$w.json --work $(RESEARCH_OUT)/options-w$$w || exit 1; done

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

# Two entry points for a new user (README.md):  make train   and   make test
# Each installs what it needs into .venv (idempotent: a stamp file records the install).
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
NUM_ENVS ?= 4
ITERATIONS ?= 10

.PHONY: train test benchmark scaling benchmark-train check-skateboard learning-check clean

$(STAMP): setup.py requirements.txt
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	# torch 2.13.0 first, pinned: a CPU build (an unpinned torch would pull CUDA).
	$(BIN)/python -m pip install -q torch==2.13.0
	$(BIN)/python -m pip install -q -r requirements.txt
	$(BIN)/python -m pip install -q --no-deps -e .
	touch $(STAMP)

train: $(STAMP)
	$(BIN)/python scripts/train.py --task papl --num_envs $(NUM_ENVS) --max_iterations $(ITERATIONS) --headless

test: $(STAMP)
	$(BIN)/python -m pytest -q

benchmark: $(STAMP)
	taskset -c 0 $(BIN)/python scripts/benchmark.py --num_envs 16 --steps 200 --repeats 5

scaling: $(STAMP)
	$(BIN)/python scripts/benchmark.py --scaling --num_envs 32 --steps 100 --repeats 7
	$(BIN)/python scripts/benchmark.py --scaling --num_envs 64 --steps 100 --repeats 7

benchmark-train: $(STAMP)
	$(BIN)/python scripts/benchmark_train.py --num_envs 32 --num_workers 1 --iterations 8 --repeats 3

learning-check: $(STAMP)
	nohup bash scripts/learning_check.sh > logs/learning_check.out 2>&1 &

check-skateboard: $(STAMP)
	$(BIN)/python scripts/check_skateboard.py --roll-deg 10

clean:
	rm -rf $(VENV) build *.egg-info

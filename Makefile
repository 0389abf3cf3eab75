# The whole set-up on a fresh machine is `make run` or `make test`: each creates the venv from
# requirements.txt and the colcon build when they are missing or older than their sources.
SHELL := /bin/bash
.SHELLFLAGS := -e -o pipefail -c
.DEFAULT_GOAL := run

PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
VENV_STAMP := $(VENV)/.requirements-installed
BUILD_STAMP := install/.colcon-built
SOURCES := $(shell find src config -type f -o -type l 2>/dev/null)
DATABASE := var/maze/observed.db
HOCKEY_DATABASE := var/hockey/observed.db
ENV := source scripts/env.sh

.PHONY: run experiment practice hockey-experiment hockey-practice test lint build benchmark clean

$(VENV_STAMP): requirements.txt
	@$(PYTHON) -c 'import sys; sys.exit(0 if sys.version_info[:2] == (3, 11) else "Python 3.11 is needed (ROS 2 Jazzy wheels); set PYTHON=/path/to/python3.11")'
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install --quiet -r requirements.txt 2>&1 | { grep -v 'is ignored: it is neither a file nor a directory' || true; }
	touch $@

# Always from scratch: a symlink install keeps links to files that were since removed.
$(BUILD_STAMP): $(VENV_STAMP) $(SOURCES)
	rm -rf build install
	$(ENV) && colcon --log-level warning build --base-paths src --symlink-install --event-handlers console_direct-
	touch $@

build: $(BUILD_STAMP)

## The main job: learn from the shipped demonstrations, then the agent plays 10 games (a table per game).
run: $(BUILD_STAMP)
	$(ENV) && ros2-run lfo_primitives_ros recognize_demonstrations bags/maze/demo_* --database $(DATABASE) --replace && cell maze_agent

$(DATABASE): $(BUILD_STAMP) $(wildcard bags/maze/demo_*/*)
	$(ENV) && ros2-run lfo_primitives_ros recognize_demonstrations bags/maze/demo_* --database $@ --replace || { rm -f $@; exit 1; }

## Learning from practice, the paper's Fig. 6 (10 runs, on the board unlike the person's where the observation-only
## agent does worst) and the hardware protocol on every board variant, in one process: CSVs, plot and a summary table.
experiment: $(DATABASE)
	$(ENV) && ros2-run lfo_sim_bridge maze_practice --database $(DATABASE) --out results/practice --workers 2 --runs 10 \
		--variant maze/variants/steel_marble.yaml --variants config/maze/variants/*.yaml

## The agent learning from practice in the live graph (5 games), into a copy of the observed database.
practice: $(DATABASE)
	rm -f var/maze/practice.db var/maze/practice.db-wal var/maze/practice.db-shm
	cp $(DATABASE) var/maze/practice.db
	$(ENV) && cell maze_practice

$(HOCKEY_DATABASE): $(BUILD_STAMP) $(wildcard bags/hockey/demo_*/*)
	$(ENV) && ros2-run lfo_primitives_ros recognize_demonstrations --task hockey bags/hockey/demo_* --database $@ --replace || { rm -f $@; exit 1; }

## Air hockey learning from practice in one process: the paper's Fig. 5 for straight and bank shots, games before and after.
hockey-experiment: $(HOCKEY_DATABASE)
	$(ENV) && ros2-run lfo_sim_bridge hockey_practice --database $(HOCKEY_DATABASE) --out results/hockey_practice

## The hockey agent learning from its own shots in the live graph (3 games), into a copy of the observed database.
hockey-practice: $(HOCKEY_DATABASE)
	rm -f var/hockey/practice.db var/hockey/practice.db-wal var/hockey/practice.db-shm
	cp $(HOCKEY_DATABASE) var/hockey/practice.db
	$(ENV) && cell hockey_practice

## Every test, as CI runs it.
test: $(BUILD_STAMP) lint
	$(ENV) && python -m pytest

lint: $(VENV_STAMP)
	$(VENV)/bin/ruff check src test benchmarks
	$(VENV)/bin/mypy

benchmark: $(BUILD_STAMP)
	$(ENV) && for b in benchmarks/[!_]*.py; do echo "== $$b"; python $$b; done

clean:
	rm -rf build install log

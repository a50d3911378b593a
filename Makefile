# mr_actuator_ros: the two commands are `make demo` and `make test`. Both create what they need
# when it is missing (.venv/ from requirements.txt, the colcon build in build/ install/ log/) and
# reuse it when it is there.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
VPY := $(VENV)/bin/python
VENV_STAMP := $(VENV)/.requirements-installed
BUILD_STAMP := install/.colcon-built
SOURCES := $(shell find mr_actuator_ros config launch -type f \( -name '*.py' -o -name '*.yaml' -o -name '*.xml' \)) \
           setup.py setup.cfg package.xml
OUT ?= out/demo
# the installed executable, where `ros2 run mr_actuator_ros mr_arm` finds it
MR_ARM := install/mr_actuator_ros/lib/mr_actuator_ros/mr_arm

.PHONY: all venv build test demo bench clean

all: build

$(VENV_STAMP): requirements.txt
	@test -x $(VPY) || $(PYTHON) -m venv $(VENV)
	$(VPY) -m pip install --quiet --upgrade 'pip==25.3'
	$(VPY) -m pip install --quiet -r requirements.txt
	touch $@

venv: $(VENV_STAMP)

$(BUILD_STAMP): $(VENV_STAMP) $(SOURCES)
	source $(VENV)/bin/activate && colcon build --packages-select mr_actuator_ros \
	    --event-handlers console_cohesion- >/dev/null
	@# numba's cache=True does not see edits of functions a kernel inlines: start clean
	find install mr_actuator_ros -name '*.nbi' -delete -o -name '*.nbc' -delete
	touch $@

build: $(BUILD_STAMP)

test: $(BUILD_STAMP)
	source $(VENV)/bin/activate && source install/local_setup.bash && \
	    python -m pytest -q test

demo: $(BUILD_STAMP)
	source $(VENV)/bin/activate && source install/local_setup.bash && \
	    $(MR_ARM) demo --out $(OUT)

bench: $(BUILD_STAMP)
	source $(VENV)/bin/activate && source install/local_setup.bash && \
	    for b in benchmarks/bench_*.py; do python $$b || exit 1; done

clean:
	rm -rf build install log out

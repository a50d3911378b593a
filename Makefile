# mr_actuator_ros: the two commands are `make demo` and `make test`. Both create what they need
# when it is missing (.venv/ from requirements.txt, the colcon build in build/ install/ log/) and
# reuse it when it is there.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
VPY := $(VENV)/bin/python
VENV_STAMP := $(VENV)/.requirements-installed
BUILD_STAMP := install/.colcon-built
SOURCES := $(shell find mr_actuator_ros config launch urdf layouts -type f \( -name '*.py' -o -name '*.yaml' -o -name '*.xml' -o -name '*.urdf' -o -name '*.json' \)) \
           setup.py setup.cfg package.xml $(wildcard mr_actuator_interfaces/*.* mr_actuator_interfaces/action/*)
OUT ?= out/demo
# the installed executable, where `ros2 run mr_actuator_ros mr_arm` finds it
MR_ARM := install/mr_actuator_ros/lib/mr_actuator_ros/mr_arm

.PHONY: all venv build test test-long test-oldest demo bench lint clean

all: build

$(VENV_STAMP): requirements.txt
	@test -x $(VPY) || $(PYTHON) -m venv $(VENV)
	$(VPY) -m pip install --quiet --upgrade 'pip==25.3'
	$(VPY) -m pip install --quiet -r requirements.txt
	touch $@

venv: $(VENV_STAMP)

$(BUILD_STAMP): $(VENV_STAMP) $(SOURCES)
	@# two packages: this one (ament_python) and mr_actuator_interfaces (ament_cmake, the action);
	@# CMake finds the ROS wheels' ament index through AMENT_PREFIX_PATH
	source $(VENV)/bin/activate && AMENT_PREFIX_PATH=$(CURDIR)/$(VENV) \
	    colcon build --paths . mr_actuator_interfaces --event-handlers console_cohesion- >/dev/null
	@# numba's cache=True does not see edits of functions a kernel inlines: start clean
	find install mr_actuator_ros -name '*.nbi' -delete -o -name '*.nbc' -delete
	touch $@

build: $(BUILD_STAMP)

# the fast suite (-m 'not long'), on two pytest-xdist workers, each on its own ROS domains
# (test/conftest.py); `make test-long`: what does not fit its budget (soaks, full-length runs)
test: $(BUILD_STAMP)
	source $(VENV)/bin/activate && source install/local_setup.bash && \
	    python -m pytest -q -n 2 --dist loadfile -m 'not long' --durations=15 test

test-long: $(BUILD_STAMP)
	source $(VENV)/bin/activate && source install/local_setup.bash && \
	    python -m pytest -q -m long --durations=15 test

demo: $(BUILD_STAMP)
	source $(VENV)/bin/activate && source install/local_setup.bash && \
	    $(MR_ARM) demo --out $(OUT)

# The lower-bound environment (requirements-oldest.txt: Ubuntu 24.04's numpy 1.26, numba 0.58, ...)
# and the core tests in it: every test not marked ros (they need the colcon build) or long. The
# source tree is imported directly (no colcon build); numba caches apart from .venv's.
VENV_OLD := .venv-oldest
OLD_STAMP := $(VENV_OLD)/.requirements-installed

$(OLD_STAMP): requirements-oldest.txt
	@test -x $(VENV_OLD)/bin/python || $(PYTHON) -m venv $(VENV_OLD)
	$(VENV_OLD)/bin/python -m pip install --quiet --upgrade 'pip==25.3'
	$(VENV_OLD)/bin/python -m pip install --quiet -r requirements-oldest.txt
	touch $@

test-oldest: $(OLD_STAMP)
	PYTHONPATH=$(CURDIR) NUMBA_CACHE_DIR=$(CURDIR)/$(VENV_OLD)/numba-cache \
	    $(VENV_OLD)/bin/python -m pytest -q -p no:cacheprovider -m 'not ros and not long' test

# ruff over the whole tree (ruff.toml); test/test_lint.py runs the same in `make test`
lint: $(VENV_STAMP)
	$(VENV)/bin/ruff check .

bench: $(BUILD_STAMP)
	source $(VENV)/bin/activate && source install/local_setup.bash && \
	    for b in benchmarks/bench_*.py; do python $$b || exit 1; done

clean:
	rm -rf build install log out $(VENV_OLD)

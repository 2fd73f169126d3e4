# motive: the two commands. Both create .venv when it is missing.
#   make demo   install and run the main job on the embedded SQLite default
#   make test   install with the test extras and run the whole suite
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
TEST_STAMP := $(VENV)/.installed-test

.PHONY: demo test clean system-deps

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip

# open3d needs the system library libusb-1.0 (and the window tests an X
# server); scripts/system_deps.sh installs them with apt-get where it can and
# says in one line what is missing where it cannot. Never fatal.
system-deps:
	@sh scripts/system_deps.sh

$(STAMP): pyproject.toml | $(PY)
	$(PY) -m pip install --quiet -e '.[view,plot]'
	touch $@

$(TEST_STAMP): pyproject.toml | $(PY)
	$(PY) -m pip install --quiet -e '.[view,plot,test]'
	touch $@ $(STAMP)

demo: system-deps $(STAMP)
	$(PY) scripts/demo.py

test: system-deps $(TEST_STAMP)
	$(PY) -m pytest -q

clean:
	rm -rf $(VENV) build *.egg-info

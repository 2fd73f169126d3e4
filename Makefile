# motive: the two commands. Both create .venv when it is missing.
#   make demo   install and run the main job on the embedded SQLite default
#   make test   install with the test extras and run the whole suite
#   make docs   install with the docs extra and build the site into site/ (strict)
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
TEST_STAMP := $(VENV)/.installed-test
DOCS_STAMP := $(VENV)/.installed-docs

.PHONY: demo test docs clean system-deps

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

# The suite builds the documentation site too (tests/test_docs.py), so the
# test install takes the docs extra.
$(TEST_STAMP): pyproject.toml | $(PY)
	$(PY) -m pip install --quiet -e '.[view,plot,test,docs]'
	touch $@ $(STAMP) $(DOCS_STAMP)

$(DOCS_STAMP): pyproject.toml | $(PY)
	$(PY) -m pip install --quiet -e '.[docs]'
	touch $@

demo: system-deps $(STAMP)
	$(PY) scripts/demo.py

test: system-deps $(TEST_STAMP)
	$(PY) -m pytest -q

# The documentation site (mkdocs.yml, docs/): a broken link or a missing API
# reference fails the build.
docs: $(DOCS_STAMP)
	NO_MKDOCS_2_WARNING=1 $(VENV)/bin/mkdocs build --strict

clean:
	rm -rf $(VENV) build site *.egg-info

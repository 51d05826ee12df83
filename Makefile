# guidedog: the two commands a user needs are `make run` and `make test`.
# Both install what is missing (Debian packages when root, then .venv with pinned packages)
# and are quick when nothing changed.

PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
# Debian packages: espeak-ng speaks; libusb-1.0-0, libudev1, libgl1 and libegl1 are what
# `import open3d` links against; tmux runs the terminal test of the console; speech-dispatcher
# runs the test of the speechd backend against the real daemon.
DEB_PACKAGES := espeak-ng libusb-1.0-0 libudev1 libgl1 libegl1 tmux speech-dispatcher

.PHONY: run test lint bench sysdeps install clean

run: install
	$(PY) -m app

test: install
	$(PY) -m ruff check app tests
	$(PY) -m mypy app
	$(PY) -m pytest

lint: install
	$(PY) -m ruff check app tests

bench: install
	$(PY) -m app bench

install: sysdeps $(STAMP)

sysdeps:
	@missing=""; \
	for p in $(DEB_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = "0" ] && command -v apt-get >/dev/null; then \
	    echo "Installing Debian packages:$$missing"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing >/dev/null || exit 1; \
	  else \
	    echo "Missing system packages:$$missing. Install them with: sudo apt-get install$$missing"; \
	    exit 1; \
	  fi; \
	fi

$(STAMP): pyproject.toml constraints.txt
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --disable-pip-version-check -c constraints.txt -e '.[dev]'
	@touch $(STAMP)

clean:
	rm -rf $(VENV) *.egg-info .pytest_cache .ruff_cache

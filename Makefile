# onroad: `make run` builds everything from a fresh clone; `make test` runs the test suite.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
SAMPLE := data/01_raw/sample_campaign/vehicle.yml
export KEDRO_DISABLE_TELEMETRY := true
export DO_NOT_TRACK := 1

.PHONY: run test viz viz-build sample clean-data

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

$(SAMPLE): | $(STAMP)
	$(BIN)/kedro run --pipelines=sample_data

sample: $(SAMPLE)

run: $(STAMP) $(SAMPLE)
	$(BIN)/kedro run

test: $(STAMP) $(SAMPLE)
	sh scripts/install_browser.sh
	$(BIN)/python -m pytest

viz: $(STAMP)
	$(BIN)/kedro viz run --no-browser --host 127.0.0.1 --port 4141

viz-build: $(STAMP)
	$(BIN)/kedro viz build

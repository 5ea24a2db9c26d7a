# python: the Python module `fringe` (pybind11 from Debian's pybind11-dev) on
# the host library, for one interpreter: PYTHON (default /usr/bin/python3,
# the one `make test` runs pytest with). `pip install ./python` builds it
# through python/build_backend.py with its own interpreter and PY_DIR.

PYTHON ?= /usr/bin/python3
PY_DIR ?= $(B)/python
PY_MOD := $(PY_DIR)/fringe/_fringe.so
PY_PKG := $(PY_DIR)/fringe/__init__.py
PY_INCLUDE = $(shell $(PYTHON) -c 'import sysconfig; print(sysconfig.get_paths()["include"])')

## python: the Python module into build/<arch>/python/fringe (PYTHON=interpreter; pip install ./python installs it)
python: $(PY_MOD) $(PY_PKG)

$(PY_DIR)/fringe_module.o: python/src/fringe_module.cpp
	$(call say,CXX,$<)
	@mkdir -p $(@D)
	$(Q)$(CXX) $(CXXFLAGS_HOST) -fvisibility=hidden -isystem $(PY_INCLUDE) $(DEPFLAGS) -c $< -o $@

$(PY_MOD): $(PY_DIR)/fringe_module.o $(HOST_A) $(LIB_A)
	$(call say,LD,$@)
	@mkdir -p $(@D)
	$(Q)$(CXX) $(LDFLAGS_SAN) -shared -Wl,--as-needed -o $@ $< $(HOST_A) $(LIB_A) $(HOST_PKG_LIBS) -lpthread

$(PY_PKG): python/fringe/__init__.py
	@mkdir -p $(@D)
	$(Q)cp $< $@

# pytest on python/tests with the module just built; the tests run the
# fringe command for the outputs they compare with (FRINGE).
test-python: python $(FRINGE_BIN)
	$(Q)FRINGE=$(abspath $(FRINGE_BIN)) PYTHONPATH=$(abspath $(PY_DIR)) \
		PYTEST_ADDOPTS="-p no:cacheprovider" $(PYTHON) -m pytest -q python/tests

.PHONY: test-python

-include $(PY_DIR)/fringe_module.d

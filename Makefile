# drillhil: hardware-in-the-loop emulator of a drill string on SocketCAN.
# `make help` lists the targets. Everything is built under build/.

CC       ?= cc
PREFIX   ?= /usr/local
DESTDIR  ?=
SAN      ?=
# SAN=1 builds apart (build-san/) so that its objects never mix with the normal build's
BUILD    ?= $(if $(filter 1,$(SAN)),build-san,build)
OPT      ?= -O2 -g

# Determinism: ISO C11 without GNU extensions, no fast-math, no FP contraction
# (an FMA would change the last bits of every integrator step).
CSTD     := -std=c11 -ffp-contract=off -fno-fast-math -fopenmp-simd
WARN     := -Wall -Wextra -Werror -pedantic -Wconversion -Wsign-conversion \
            -Wdouble-promotion -Wswitch-enum -Wfloat-equal -Wshadow -Wundef \
            -Wstrict-prototypes -Wmissing-prototypes -Wcast-align -Wformat=2 \
            -Wvla -Wnull-dereference
CPPFLAGS += -D_DEFAULT_SOURCE -I. -Isrc
CFLAGS   += $(CSTD) $(WARN) $(OPT)
LDLIBS   += -linih -ljansson -lm
# the command layer only: JUnit merging (test --merge) and the per-job CAN bus (test --jobs)
CPPFLAGS += -isystem /usr/include/libxml2
CLI_LDLIBS := -lmnl # libxml2: loaded by --merge only (src/cli/xml_lib.h)
# SAN=1: UBSan (with float-cast-overflow, which -fsanitize=undefined leaves out in GCC) for every
# program; ASan as well for what runs on the host only (unit tests, corpus replays: objects under
# $(BUILD)/asan/), since ASan cannot start in the user-mode-linux guest (docs/reliability.md).
HOST_SAN :=
HOSTB    := $(BUILD)
ifeq ($(SAN),1)
SAN_UB   := -fsanitize=undefined,float-cast-overflow -fno-sanitize-recover=all
CFLAGS   += $(SAN_UB) -fno-omit-frame-pointer
LDFLAGS  += $(SAN_UB)
HOST_SAN := -fsanitize=address
HOSTB    := $(BUILD)/asan
ifneq (,$(findstring clang,$(CC)))
# clang (CC=clang: its UBSan on the host side): glibc's NAN and INFINITY are float constants
# there, so each `double x = NAN` is a promotion to it; GCC, the project's compiler, keeps
# -Wdouble-promotion's real findings
CFLAGS   += -Wno-double-promotion
endif
# Every report of a test run, host and guest (which shares the file system), is written to
# $(BUILD)/san-reports/ and fails the run even where a test looked only at output, not at the
# exit status. (test_unprivileged's setpriv --reset-env drops these: its reports go to stderr.)
SAN_REPORTS := $(abspath $(BUILD))/san-reports
export UBSAN_OPTIONS := print_stacktrace=1:log_path=$(SAN_REPORTS)/ubsan
export ASAN_OPTIONS := log_path=$(SAN_REPORTS)/asan
SAN_RESET := rm -rf $(SAN_REPORTS) && mkdir -p -m 1777 $(SAN_REPORTS) &&
SAN_CHECK := ; rc=$$?; n=$$(ls $(SAN_REPORTS) | wc -l); if [ "$$n" -gt 0 ]; then \
    head -n 20 $(SAN_REPORTS)/*; echo "SAN=1: $$n sanitizer reports in $(SAN_REPORTS)"; exit 1; fi; exit $$rc
endif

# Sources by role (see docs/architecture.md). New files are picked up by wildcard.
LIB_SRC  := $(wildcard canbus/*.c dbc/*.c src/plant/*.c src/sim/*.c src/run/*.c src/config/*.c src/inspect/*.c src/canopen/*.c)
CLI_SRC  := $(wildcard src/cli/*.c)
FWC_SRC  := $(wildcard firmware-sim/core/*.c)
FWH_SRC  := $(wildcard firmware-sim/host/*.c)
UNIT_SRC := $(wildcard tests/unit/test_*.c)
# libFuzzer harnesses tests/fuzz/fuzz_NAME.c, corpora tests/fuzz/NAME/ (make fuzz; make test replays)
FUZZ_NAMES := $(patsubst tests/fuzz/fuzz_%.c,%,$(filter-out tests/fuzz/fuzz_util.c,$(wildcard tests/fuzz/fuzz_*.c)))
TEST_HELPER_SRC := $(wildcard tests/unit/helpers/*.c)
# the bench programs link the helpers that need no cmocka (loop_fixture.c and tmp_text.c assert with it)
BENCH_HELPER_SRC := $(filter-out tests/unit/helpers/loop_fixture.c tests/unit/helpers/tmp_text.c,$(TEST_HELPER_SRC))
ITEST_SRC := $(wildcard tests/integration/*.c)
BENCH_SRC := $(filter-out tests/bench/malloc_count.c,$(wildcard tests/bench/*.c))

obj = $(patsubst %.c,$(BUILD)/obj/%.o,$(1))
hobj = $(patsubst %.c,$(HOSTB)/obj/%.o,$(1))

LIB      := $(BUILD)/libdrillhil.a
FWCORE   := $(BUILD)/libfwcore.a
DRILLHIL := $(BUILD)/drillhil
DRIVEFW  := $(BUILD)/drive-fw
UNIT_BIN := $(patsubst tests/unit/%.c,$(BUILD)/tests/%,$(UNIT_SRC))
FUZZ_REPLAY_BIN := $(patsubst %,$(BUILD)/tests/test_fuzz_%,$(FUZZ_NAMES))
UNIT_BIN += $(FUZZ_REPLAY_BIN)
# C helper programs of the integration tests (peers, probes): build/itests/NAME
ITEST_BIN := $(patsubst tests/integration/%.c,$(BUILD)/itests/%,$(ITEST_SRC))
PROGRAMS := $(DRILLHIL) $(if $(FWH_SRC),$(DRIVEFW))
# make bench's programs (tests/bench/*.c: build/bench/NAME) and its LD_PRELOAD allocation counter
BENCH_BIN := $(patsubst tests/bench/%.c,$(BUILD)/bench/%,$(BENCH_SRC)) $(BUILD)/bench/malloc_count.so

.SECONDARY:
.PHONY: all deps demo test unit integration host-tests build-o0 bench bench-deps lint format docs install uninstall clean help fuzz memcheck memcheck-selftest install-api uninstall-api
all: $(PROGRAMS)

help:
	@echo "make            build everything into $(BUILD)/ (SAN=1: UBSan, ASan too for host-only tests, into build-san/; OPT=-O0 -g: debug)"
	@echo "make deps       install the Debian packages drillhil needs (as root)"
	@echo "make demo       deps + build + the stick-slip demo on vcan0 (outputs under out/; DEMO_PROTOCOL=cia402: over CANopen)"
	@echo "make test       unit tests + integration tests on a real vcan0 (native or user-mode-linux)"
	@echo "make unit       unit tests only (no vcan0 needed)"
	@echo "make integration  integration tests only, through tests/harness/vcan-run"
	@echo "make host-tests  the heavy host-side tests only (tests/host: no bus)"
	@echo "make bench      HIL figures vs peers in one run: loop timing, response, system calls, footprint, throughput (docs/performance.md)"
	@echo "make bench-deps install the Debian packages only make bench needs: $(BENCH_PKGS) (as root)"
	@echo "make fuzz       each libFuzzer harness of tests/fuzz for FUZZ_SECONDS (default 60; clang; FUZZ=sdo: that one only)"
	@echo "make memcheck   valgrind memcheck on a short lockstep run (emulator and drive-fw on vcan0)"
	@echo "make memcheck-selftest  memcheck must fail on a planted leak and invalid read (tests/memcheck_probe.c)"
	@echo "make lint       clang-tidy, cppcheck and the clang-format check of FORMAT_SRC"
	@echo "make format     clang-format -i on FORMAT_SRC (.clang-format)"
	@echo "make docs       regenerate docs/protocol.md and docs/configuration.md"
	@echo "make install PREFIX=/usr/local DESTDIR=   install programs, DBC, docs, libdrillhil.so, drillhil.h, drillhil.pc, the Python package"
	@echo "make clean      remove $(BUILD)/ and out/"

# --- build --------------------------------------------------------------------
$(BUILD)/obj/%.o: %.c
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -MMD -MP -c $< -o $@

# The firmware core must stay portable: it is compiled freestanding as well.
$(BUILD)/obj/firmware-sim/core/%.o: firmware-sim/core/%.c
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -ffreestanding -MMD -MP -c $< -o $@

# Archives are written anew (rm first): `ar r` would keep the object of a source that was removed.

# Tests assert bit-exact results on purpose: == on doubles is what they mean.
$(BUILD)/obj/tests/%.o: tests/%.c
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -Wno-float-equal -MMD -MP -c $< -o $@

$(LIB): $(call obj,$(LIB_SRC))
	@mkdir -p $(@D)
	rm -f $@ && $(AR) rcs $@ $^

$(FWCORE): $(call obj,$(FWC_SRC))
	@mkdir -p $(@D)
	rm -f $@ && $(AR) rcs $@ $^

$(DRILLHIL): $(call obj,$(CLI_SRC)) $(LIB) $(FWCORE)
	$(CC) $(LDFLAGS) $^ $(LDLIBS) $(CLI_LDLIBS) -o $@

$(DRIVEFW): $(call obj,$(FWH_SRC)) $(FWCORE) $(LIB)
	$(CC) $(LDFLAGS) $^ $(LDLIBS) -o $@

# drive-fw's option layer and CANopen master are library-like (no main): unit tests reach them too
DFW_OPTS_SRC := $(wildcard firmware-sim/host/dfw_opts.c firmware-sim/host/com_master.c)

$(BUILD)/tests/%: $(HOSTB)/obj/tests/unit/%.o $(call hobj,$(TEST_HELPER_SRC) $(DFW_OPTS_SRC)) \
                  $(HOSTB)/libdrillhil.a $(HOSTB)/libfwcore.a
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) $(HOST_SAN) $^ -lcmocka $(LDLIBS) -o $@

ifeq ($(SAN),1)
# the host-only copies with ASan (the same flags otherwise, as the rules above give them)
$(HOSTB)/obj/%.o: %.c
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(HOST_SAN) $(if $(filter tests/%,$<),-Wno-float-equal) \
	    $(if $(filter firmware-sim/core/%,$<),-ffreestanding) -MMD -MP -c $< -o $@

$(HOSTB)/libdrillhil.a: $(call hobj,$(LIB_SRC))
	rm -f $@ && $(AR) rcs $@ $^

$(HOSTB)/libfwcore.a: $(call hobj,$(FWC_SRC))
	rm -f $@ && $(AR) rcs $@ $^
endif

$(BUILD)/itests/%: $(BUILD)/obj/tests/integration/%.o $(LIB) $(FWCORE)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) $^ $(LDLIBS) -o $@

$(BUILD)/bench/%: $(BUILD)/obj/tests/bench/%.o $(call obj,$(BENCH_HELPER_SRC)) $(LIB)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) $^ $(LDLIBS) -o $@

$(BUILD)/bench/malloc_count.so: tests/bench/malloc_count.c
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -fPIC -shared $< -o $@

# --- fuzzing (docs/reliability.md) --------------------------------------------
# make test: each harness linked with replay_main.c (no libFuzzer) replays its corpus once.
$(HOSTB)/obj/tests/fuzz/replay_%.o: tests/fuzz/replay_main.c
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(HOST_SAN) -DFUZZ_CORPUS='"tests/fuzz/$*"' -c $< -o $@

$(FUZZ_REPLAY_BIN): $(BUILD)/tests/test_fuzz_%: $(HOSTB)/obj/tests/fuzz/fuzz_%.o $(HOSTB)/obj/tests/fuzz/fuzz_util.o \
                    $(HOSTB)/obj/tests/fuzz/replay_%.o $(HOSTB)/libdrillhil.a
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) $(HOST_SAN) $^ $(LDLIBS) -o $@

# fuzz_gnuplot drives the command layer's script writer (not in the library): its objects too.
GNUPLOT_FUZZ_SRC := src/cli/gnuplot.c src/cli/cli_file.c src/cli/cli_proc.c
$(BUILD)/tests/test_fuzz_gnuplot: $(call hobj,$(GNUPLOT_FUZZ_SRC))

# make fuzz: clang's libFuzzer with ASan+UBSan, the library rebuilt for it under $(BUILD)/fuzz/.
# New inputs go to $(BUILD)/fuzz/corpus/NAME (the tree's corpus is only read); a crash is
# written to tests/fuzz/NAME/crash-* (commit it with the fix: make test replays it).
FUZZ_CC      ?= clang
FUZZ_SECONDS ?= 60
FUZZ_ARGS    ?= -max_len=16384
FUZZ         ?= $(FUZZ_NAMES)
FUZZ_SAN     := -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=undefined
FUZZ_CFLAGS  := $(CSTD) -g -O1 -fno-omit-frame-pointer $(FUZZ_SAN)
FUZZ_BIN     := $(patsubst %,$(BUILD)/fuzz/fuzz_%,$(FUZZ_NAMES))
$(BUILD)/fuzz/obj/%.o: %.c
	@mkdir -p $(@D)
	$(FUZZ_CC) $(CPPFLAGS) $(FUZZ_CFLAGS) -fsanitize=fuzzer-no-link -c $< -o $@

$(BUILD)/fuzz/libdrillhil.a: $(patsubst %.c,$(BUILD)/fuzz/obj/%.o,$(LIB_SRC))
	rm -f $@ && $(AR) rcs $@ $^

$(FUZZ_BIN): $(BUILD)/fuzz/fuzz_%: $(BUILD)/fuzz/obj/tests/fuzz/fuzz_%.o $(BUILD)/fuzz/obj/tests/fuzz/fuzz_util.o \
             $(BUILD)/fuzz/libdrillhil.a
	$(FUZZ_CC) $(FUZZ_CFLAGS) -fsanitize=fuzzer $^ $(LDLIBS) -o $@
$(BUILD)/fuzz/fuzz_gnuplot: $(patsubst %.c,$(BUILD)/fuzz/obj/%.o,$(GNUPLOT_FUZZ_SRC))

fuzz: $(patsubst %,$(BUILD)/fuzz/fuzz_%,$(FUZZ))
	@for n in $(FUZZ); do \
	    mkdir -p $(BUILD)/fuzz/corpus/$$n; \
	    echo "fuzz $$n: $(FUZZ_SECONDS) s"; \
	    $(BUILD)/fuzz/fuzz_$$n -max_total_time=$(FUZZ_SECONDS) -print_final_stats=1 $(FUZZ_ARGS) \
	        -artifact_prefix=tests/fuzz/$$n/ $(BUILD)/fuzz/corpus/$$n tests/fuzz/$$n \
	        >$(BUILD)/fuzz/$$n.log 2>&1; rc=$$?; \
	    grep -E '^stat::number_of_executed_units|^stat::peak_rss_mb|ERROR|SUMMARY' $(BUILD)/fuzz/$$n.log | sed 's/^/    /'; \
	    if [ $$rc -ne 0 ]; then echo "fuzz $$n: FAILED (exit $$rc, see $(BUILD)/fuzz/$$n.log)"; exit 1; fi; \
	done; echo "fuzz: no crash"

# --- dependencies (Debian packages only) --------------------------------------
DEPS_PKGS := build-essential pkg-config libcmocka-dev libinih-dev libjansson-dev libxml2-dev libmnl-dev can-utils \
             user-mode-linux kmod iproute2 python3 python3-can python3-canmatrix \
             python3-numpy python3-pytest gnuplot-nox clang-tidy cppcheck clang-format time tmux parallel \
             clang libclang-rt-14-dev valgrind strace
# Only make bench needs these (cyclictest, GNU Octave): not in DEPS_PKGS, which CI installs.
BENCH_PKGS := rt-tests octave
# $(call install_pkgs,TARGET,PACKAGES): install those of PACKAGES that are missing (as root).
define install_pkgs
	@missing=$$(for p in $(2); do dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null \
	    | grep -q '^install ok installed' || echo $$p; done); \
	if [ -z "$$missing" ]; then echo "$(1): all $(words $(2)) packages installed"; exit 0; fi; \
	echo "$(1): missing:" $$missing; \
	if [ "$$(id -u)" != 0 ]; then \
	    echo "$(1): run as root: apt-get update && apt-get install -y --no-install-recommends $(2)"; exit 1; fi; \
	apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends $(2)
endef
deps:
	$(call install_pkgs,deps,$(DEPS_PKGS))

bench-deps:
	$(call install_pkgs,bench-deps,$(BENCH_PKGS))

# --- tests --------------------------------------------------------------------
TEST_TIMEOUT ?= $(if $(filter 1,$(SAN)),3600,1800)
UNIT_TEST_TIMEOUT ?= $(if $(filter 1,$(SAN)),900,120)
test: all $(UNIT_BIN) $(ITEST_BIN) build-o0
	@$(SAN_RESET) BUILD=$(BUILD) TEST_TIMEOUT=$(TEST_TIMEOUT) UNIT_TEST_TIMEOUT=$(UNIT_TEST_TIMEOUT) tests/run-tests.sh all $(SAN_CHECK)

# The -O0 twin that test_batch_cli.sh compares bit for bit with $(BUILD): built here on the host,
# not by the test inside the guest's one slow CPU.
build-o0:
	@$(MAKE) -s --no-print-directory SAN= BUILD=build-o0 OPT="-O0 -g" build-o0/drillhil

unit: all $(UNIT_BIN)
	@$(SAN_RESET) BUILD=$(BUILD) UNIT_TEST_TIMEOUT=$(UNIT_TEST_TIMEOUT) tests/run-tests.sh unit $(SAN_CHECK)

integration: all $(ITEST_BIN)
	@$(SAN_RESET) BUILD=$(BUILD) TEST_TIMEOUT=$(TEST_TIMEOUT) tests/run-tests.sh integration $(SAN_CHECK)

host-tests: all $(ITEST_BIN)
	@$(SAN_RESET) BUILD=$(BUILD) tests/run-tests.sh host $(SAN_CHECK)

# --- the main job -------------------------------------------------------------
DEMO_CLOCK ?= lockstep
DEMO_PROTOCOL ?= dbc
demo: deps
	@$(MAKE) --no-print-directory all
	@DEMO_CLOCK=$(DEMO_CLOCK) DEMO_PROTOCOL=$(DEMO_PROTOCOL) BUILD=$(BUILD) firmware-sim/demo/run-demo.sh

bench: all $(BENCH_BIN)
	@BUILD=$(BUILD) tests/bench/run-bench.sh

# --- quality ------------------------------------------------------------------
# valgrind memcheck over a short lockstep run: the emulator and drive-fw on vcan0 (docs/reliability.md)
memcheck: all
	@tests/harness/vcan-run -- env BUILD=$(BUILD) tests/memcheck.sh

# memcheck-selftest: memcheck must fail on a definite leak in the emulator and on an invalid read
# in drive-fw, planted at their start by tests/memcheck_probe.c (LD_PRELOAD; two guest runs).
$(BUILD)/memcheck_probe.so: tests/memcheck_probe.c
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) -std=c11 -O0 -g -fPIC -shared $< -o $@

memcheck-selftest: all $(BUILD)/memcheck_probe.so
	@for c in "drillhil:leak|definitely lost: 16 bytes" "drive-fw:read|Invalid read of size 1"; do \
	    probe=$${c%%|*}; want=$${c#*|}; \
	    out=$$(LD_PRELOAD=$(abspath $(BUILD)/memcheck_probe.so) MEMCHECK_PROBE=$$probe \
	        tests/harness/vcan-run -- env BUILD=$(BUILD) tests/memcheck.sh 2>&1); rc=$$?; \
	    if [ $$rc -eq 0 ] || ! printf '%s\n' "$$out" | grep -q "$$want"; then \
	        echo "memcheck-selftest: $$probe: exit $$rc, no '$$want'"; exit 1; fi; \
	    echo "memcheck-selftest: $$probe: memcheck failed (exit $$rc) with '$$want'"; \
	done

# All three always run and lint fails if any finds anything: .clang-tidy makes every
# clang-tidy warning an error (non-zero exit), cppcheck exits 1 on any finding, and
# clang-format --dry-run -Werror fails on a file of FORMAT_SRC that .clang-format would change.
# LINT_SRC/LINT_DIRS/FORMAT_SRC narrow it (tests/harness/test_lint.sh checks that a finding fails it).
LINT_SRC  ?= $(LIB_SRC) $(CLI_SRC) $(FWC_SRC) $(FWH_SRC)
LINT_HDR  ?= $(wildcard canbus/*.h dbc/*.h src/*.h src/*/*.h firmware-sim/*/*.h)
# the tests' C sources get clang-tidy and cppcheck too (not the format check: they keep their layout)
LINT_TEST_SRC ?= $(UNIT_SRC) $(TEST_HELPER_SRC) $(ITEST_SRC) $(wildcard tests/fuzz/*.c tests/bench/*.c tests/*.c)
LINT_DIRS ?= canbus dbc src firmware-sim tests
LINT_JOBS ?= $(shell nproc 2>/dev/null || echo 1)
FORMAT_SRC ?= $(LINT_SRC) $(LINT_HDR)
lint:
	@rc=0; \
	printf '%s\n' $(LINT_SRC) $(LINT_TEST_SRC) | xargs -P $(LINT_JOBS) -I{} clang-tidy --quiet {} -- $(CPPFLAGS) $(CSTD) || rc=1; \
	cppcheck --quiet --error-exitcode=1 --enable=warning,performance,portability \
	    --inline-suppr --std=c11 -I. -Isrc -D_DEFAULT_SOURCE $(LINT_DIRS) || rc=1; \
	if [ -n "$(strip $(FORMAT_SRC))" ]; then \
	    clang-format --style=file --dry-run -Werror $(FORMAT_SRC) || rc=1; fi; \
	if [ $$rc -ne 0 ]; then echo "lint: findings above (format: make format)" >&2; else echo "lint: clean"; fi; \
	exit $$rc

format:
	clang-format --style=file -i $(FORMAT_SRC)

docs: $(DRILLHIL)
	@mkdir -p docs
	$(DRILLHIL) protocol --dbc dbc/drillstring.dbc > docs/protocol.md.tmp && mv docs/protocol.md.tmp docs/protocol.md
	$(DRILLHIL) config --markdown > docs/configuration.md.tmp && mv docs/configuration.md.tmp docs/configuration.md

# --- install ------------------------------------------------------------------
install: all
	install -d $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(PREFIX)/share/drillhil $(DESTDIR)$(PREFIX)/share/doc/drillhil
	install -m 755 $(PROGRAMS) $(DESTDIR)$(PREFIX)/bin/
	install -m 644 dbc/*.dbc $(DESTDIR)$(PREFIX)/share/drillhil/
	install -d $(DESTDIR)$(PREFIX)/share/drillhil/scenarios
	install -m 644 tests/scenarios/*.ini $(DESTDIR)$(PREFIX)/share/drillhil/scenarios/
	install -d $(DESTDIR)$(PREFIX)/share/drillhil/scenarios/faults
	install -m 644 tests/scenarios/faults/*.ini $(DESTDIR)$(PREFIX)/share/drillhil/scenarios/faults/
	install -m 755 tests/harness/vcan-run $(DESTDIR)$(PREFIX)/bin/drillhil-vcan-run
	install -m 644 README.md docs/*.md $(DESTDIR)$(PREFIX)/share/doc/drillhil/

uninstall:
	rm -f $(addprefix $(DESTDIR)$(PREFIX)/bin/,$(notdir $(PROGRAMS)) drillhil-vcan-run)
	rm -rf $(DESTDIR)$(PREFIX)/share/drillhil $(DESTDIR)$(PREFIX)/share/doc/drillhil

# --- libdrillhil.so, the drillhil Python package, pkg-config (issue 24) --------------------------
# The public C API (src/api/drillhil.h) over the library's objects compiled again with -fPIC under
# $(BUILD)/pic/, so that the static build's objects are untouched; only the dh_ functions are
# exported (src/api/drillhil.map); soname libdrillhil.so.MAJOR. make install adds the library, the
# header, drillhil.pc, and the Python package python/drillhil (ctypes over the library, no compiled
# extension) where /usr/bin/python3 finds it, with the entry point of its pytest plugin.
API_SRC   := $(wildcard src/api/*.c)
API_MAJOR := $(shell sed -n 's/^.define DH_VERSION_MAJOR //p' src/api/drillhil.h)
API_VER   := $(API_MAJOR).$(shell sed -n 's/^.define DH_VERSION_MINOR //p' src/api/drillhil.h).$(shell sed -n 's/^.define DH_VERSION_PATCH //p' src/api/drillhil.h)
SHLIB     := $(BUILD)/libdrillhil.so
pic = $(patsubst %.c,$(BUILD)/pic/%.o,$(1))
# /usr: Debian's python3 looks in /usr/lib/python3/dist-packages; any other prefix in lib/python3.X
PY_SITE   ?= $(if $(filter /usr,$(PREFIX)),$(PREFIX)/lib/python3/dist-packages,$(PREFIX)/lib/$(shell /usr/bin/python3 -c 'import sys; print("python%d.%d" % sys.version_info[:2])' 2>/dev/null || echo python3)/dist-packages)
PY_DIST   := drillhil-$(API_VER).dist-info

all: $(SHLIB)
LINT_SRC += $(API_SRC)

$(BUILD)/pic/%.o: %.c
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -fPIC -MMD -MP -c $< -o $@

$(BUILD)/pic/firmware-sim/core/%.o: firmware-sim/core/%.c
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -ffreestanding -fPIC -MMD -MP -c $< -o $@

# the firmware core too: src/run/cosim.c runs it
$(SHLIB): $(call pic,$(API_SRC) $(LIB_SRC) $(FWC_SRC)) src/api/drillhil.map
	$(CC) $(LDFLAGS) -shared -Wl,-soname,libdrillhil.so.$(API_MAJOR) -Wl,--version-script=src/api/drillhil.map \
	    -Wl,--no-undefined $(filter %.o,$^) $(LDLIBS) -o $@
	ln -sf libdrillhil.so $(BUILD)/libdrillhil.so.$(API_MAJOR)

# the C test of the API links the shared library itself: what a user's program sees
$(BUILD)/tests/test_api: $(HOSTB)/obj/tests/unit/test_api.o $(SHLIB)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) $(HOST_SAN) $< -L$(BUILD) -Wl,-rpath,$(abspath $(BUILD)) -l:libdrillhil.so -lcmocka -o $@

install: install-api
install-api: $(SHLIB)
	install -d $(DESTDIR)$(PREFIX)/lib/pkgconfig $(DESTDIR)$(PREFIX)/include $(DESTDIR)$(PY_SITE)/drillhil \
	    $(DESTDIR)$(PY_SITE)/$(PY_DIST)
	install -m 755 $(SHLIB) $(DESTDIR)$(PREFIX)/lib/libdrillhil.so.$(API_VER)
	ln -sf libdrillhil.so.$(API_VER) $(DESTDIR)$(PREFIX)/lib/libdrillhil.so.$(API_MAJOR)
	ln -sf libdrillhil.so.$(API_MAJOR) $(DESTDIR)$(PREFIX)/lib/libdrillhil.so
	install -m 644 src/api/drillhil.h $(DESTDIR)$(PREFIX)/include/drillhil.h
	sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@VERSION@|$(API_VER)|' src/api/drillhil.pc.in \
	    > $(DESTDIR)$(PREFIX)/lib/pkgconfig/drillhil.pc
	install -m 644 python/drillhil/*.py $(DESTDIR)$(PY_SITE)/drillhil/
	printf 'Metadata-Version: 2.1\nName: drillhil\nVersion: %s\nSummary: %s\n' $(API_VER) \
	    'drillhil HIL bench from Python (ctypes over libdrillhil.so) and its pytest plugin' \
	    > $(DESTDIR)$(PY_SITE)/$(PY_DIST)/METADATA
	printf '[pytest11]\ndrillhil = drillhil.pytest_plugin\n' > $(DESTDIR)$(PY_SITE)/$(PY_DIST)/entry_points.txt
	printf 'drillhil\n' > $(DESTDIR)$(PY_SITE)/$(PY_DIST)/top_level.txt

uninstall: uninstall-api
uninstall-api:
	rm -f $(DESTDIR)$(PREFIX)/lib/libdrillhil.so $(DESTDIR)$(PREFIX)/lib/libdrillhil.so.$(API_MAJOR) \
	    $(DESTDIR)$(PREFIX)/lib/libdrillhil.so.$(API_VER) $(DESTDIR)$(PREFIX)/include/drillhil.h \
	    $(DESTDIR)$(PREFIX)/lib/pkgconfig/drillhil.pc
	rm -rf $(DESTDIR)$(PY_SITE)/drillhil $(DESTDIR)$(PY_SITE)/$(PY_DIST)

clean:
	rm -rf $(BUILD) out

-include $(shell find $(BUILD)/obj $(BUILD)/asan/obj $(BUILD)/pic -name '*.d' 2>/dev/null)

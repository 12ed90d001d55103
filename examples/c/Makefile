# Builds the example against the release library and runs it:
#   make -C examples/c          (after `cargo build --release`, or builds it first)
# Set TARGET_DIR if cargo writes elsewhere (e.g. CARGO_TARGET_DIR).
ROOT := $(abspath $(CURDIR)/../..)
TARGET_DIR ?= $(if $(CARGO_TARGET_DIR),$(CARGO_TARGET_DIR),$(ROOT)/target)
LIB_DIR := $(TARGET_DIR)/release
CC ?= cc
CFLAGS ?= -std=c99 -Wall -Wextra -Wpedantic -Werror -O2
BUILD := $(TARGET_DIR)/examples-c

FMU_DIR ?= $(TARGET_DIR)/fmu
PYTHON ?= $(if $(wildcard $(ROOT)/.venv/bin/python),$(ROOT)/.venv/bin/python,python3)

.PHONY: run lib clean string_bitrock

run: $(BUILD)/drill
	$(BUILD)/drill

# cargo decides whether the library is up to date.
lib:
	cd $(ROOT) && cargo build --release --lib --no-default-features

$(BUILD)/drill: drill.c $(ROOT)/include/dbtd.h | lib
	mkdir -p $(BUILD)
	$(CC) $(CFLAGS) -I$(ROOT)/include drill.c -o $@ -L$(LIB_DIR) -ldbtd -Wl,-rpath,$(LIB_DIR)

# The C coupling example on BitRock.fmu (built by `cargo run --release -p fmu -- --no-run`).
string_bitrock: $(BUILD)/string_bitrock
	rm -rf $(BUILD)/BitRock && $(PYTHON) -m zipfile -e $(FMU_DIR)/BitRock.fmu $(BUILD)/BitRock
	$(BUILD)/string_bitrock $(BUILD)/BitRock 5 20 0.001 $(BUILD)/string_bitrock.csv

$(BUILD)/string_bitrock: string_bitrock.c
	mkdir -p $(BUILD)
	$(CC) $(CFLAGS) string_bitrock.c -o $@ -ldl -lm

clean:
	rm -rf $(BUILD)

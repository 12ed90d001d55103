# Builds the example against the release library and runs it:
#   make -C examples/c          (after `cargo build --release`, or builds it first)
# Set TARGET_DIR if cargo writes elsewhere (e.g. CARGO_TARGET_DIR).
ROOT := $(abspath $(CURDIR)/../..)
TARGET_DIR ?= $(if $(CARGO_TARGET_DIR),$(CARGO_TARGET_DIR),$(ROOT)/target)
LIB_DIR := $(TARGET_DIR)/release
CC ?= cc
CFLAGS ?= -std=c99 -Wall -Wextra -Wpedantic -Werror -O2
BUILD := $(TARGET_DIR)/examples-c

.PHONY: run lib clean

run: $(BUILD)/drill
	$(BUILD)/drill

# cargo decides whether the library is up to date.
lib:
	cd $(ROOT) && cargo build --release --lib

$(BUILD)/drill: drill.c $(ROOT)/include/dbtd.h | lib
	mkdir -p $(BUILD)
	$(CC) $(CFLAGS) -I$(ROOT)/include drill.c -o $@ -L$(LIB_DIR) -ldbtd -Wl,-rpath,$(LIB_DIR)

clean:
	rm -rf $(BUILD)

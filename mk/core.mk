# The portable core: src/*.c -> $(BUILD)/core/*.o -> $(BUILD)/libqvr.a
CORE_SRCS := $(wildcard src/*.c)
CORE_OBJS := $(patsubst src/%.c,$(BUILD)/core/%.o,$(CORE_SRCS))
CORE_LIB  := $(BUILD)/libqvr.a

$(BUILD)/core/%.o: src/%.c $(wildcard src/*.h) | $(BUILD)/core
	$(CC) $(CORE_CFLAGS) -c $< -o $@

$(CORE_LIB): $(CORE_OBJS)
	rm -f $@ && ar rcs $@ $^

$(BUILD)/core:
	mkdir -p $@

# The table generator and the committed tables (tests/test_fixed.c checks they agree).
$(BUILD)/gen_tables: tools/gen_tables.c | $(BUILD)/core
	$(CC) -O2 -Wall -o $@ $< -lm

.PHONY: tables
tables: $(BUILD)/gen_tables
	$(BUILD)/gen_tables > src/qvr_tables.c.tmp && mv src/qvr_tables.c.tmp src/qvr_tables.c

# Fixed-point against the double reference, as a table in README.md.
.PHONY: accuracy
accuracy: $(BUILD)/qvr
	QVR=$(BUILD)/qvr tools/accuracy_table.sh --readme

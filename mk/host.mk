# The host program build/qvr: every host-sim/*.c (other areas' files such as reference.c and
# stream*.c join automatically), linked with the core library, libpng and Teem.
HOST_SRCS := $(wildcard host-sim/*.c)
HOST_OBJS := $(patsubst host-sim/%.c,$(BUILD)/host/%.o,$(HOST_SRCS))
# Everything but main.o, for tests that call the host code (scene, loaders, TF, pixels):
# link $(HOST_LIB) $(CORE_LIB) $(HOST_LIBS).
HOST_LIB  := $(BUILD)/libqvrhost.a
PNG_CFLAGS := $(shell pkg-config --cflags libpng 2>/dev/null)
# Teem has no pkg-config file on Debian: its headers are <teem/*.h>, its library /usr/lib/libteem.so.
# -pthread: the render pool (host-sim/render_pool.c).
HOST_LIBS := $(shell pkg-config --libs libpng 2>/dev/null || echo -lpng) -lteem -lm -pthread

$(BUILD)/host/%.o: host-sim/%.c $(wildcard host-sim/*.h) $(wildcard src/*.h) | $(BUILD)/host
	$(CC) $(HOST_CFLAGS) $(PNG_CFLAGS) -pthread -c $< -o $@

# Linked from the objects, not the archive, so main.o's weak hooks (qvr_stream_main,
# qvr_ref_render) pick up stream*.c and reference.c when those files exist.
$(BUILD)/qvr: $(HOST_OBJS) $(CORE_LIB)
	$(CC) $(HOST_LDFLAGS) $(HOST_OBJS) $(CORE_LIB) $(HOST_LIBS) -o $@

$(HOST_LIB): $(filter-out $(BUILD)/host/main.o,$(HOST_OBJS))
	rm -f $@ && ar rcs $@ $^

$(BUILD)/host:
	mkdir -p $@

# The built-in Marschner-Lobb volume, an oblique view, with the render statistics.
demo: $(BUILD)/qvr
	$(BUILD)/qvr render --demo ml41 --tf vtk-ramp --azimuth 30 --elevation 20 --size 256x256 \
	  -o demo.png --stats
	@echo "wrote demo.png"

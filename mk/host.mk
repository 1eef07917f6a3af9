# The host program build/qvr: every host-sim/<room>/*.c and *.cc (cli/, io/, ref/, render/,
# video/, ...), linked with the core library and the host libraries below. C++ appears only
# where a dependency is C++ (GDCM), behind a file with a C interface.
HOST_SRCS   := $(wildcard host-sim/*/*.c)
HOST_CXX_SRCS := $(wildcard host-sim/*/*.cc)
HOST_HDRS   := $(wildcard host-sim/*/*.h)
HOST_OBJS   := $(patsubst host-sim/%.c,$(BUILD)/host/%.o,$(HOST_SRCS)) \
               $(patsubst host-sim/%.cc,$(BUILD)/host/%.o,$(HOST_CXX_SRCS))
# Everything but cli/main.o, for tests that call the host code (scene, loaders, TF, pixels):
# link $(HOST_LIB) $(CORE_LIB) $(HOST_LIBS).
HOST_LIB  := $(BUILD)/libqvrhost.a
CXX       ?= c++
# libarchive and libplist: InVesalius .inv3 projects (host-sim/io/inv3.c); json-c and expat:
# ParaView and 3D Slicer TF presets (host-sim/tf/import_paraview.c, import_slicer.c).
HOST_PKGS := libpng zlib libarchive libplist-2.0 json-c expat
HOST_PKG_CFLAGS := $(shell pkg-config --cflags $(HOST_PKGS) 2>/dev/null)
# nifticlib (libnifti2-dev, host-sim/io/nifti.c) has no pkg-config file: its headers include
# <znzlib.h> from /usr/include/nifti, its libraries are libnifti2 and libznz.
HOST_PKG_CFLAGS += -I/usr/include/nifti
# Teem has no pkg-config file on Debian: its headers are <teem/*.h>, its library /usr/lib/libteem.so.
# -pthread: the render pool (host-sim/render/render_pool.c).
HOST_LIBS := $(shell pkg-config --libs $(HOST_PKGS) 2>/dev/null || echo -lpng -lz -larchive -lplist-2.0 -ljson-c -lexpat) -lteem -lnifti2 -lznz -lm -pthread
# GDCM (libgdcm-dev, host-sim/io/dicom_gdcm.cc) has no pkg-config file either: headers in
# /usr/include/gdcm-3.0; MSFF (images, readers, IPPSorter) needs DSED (data sets) and Common.
HOST_GDCM_CXXFLAGS := -I/usr/include/gdcm-3.0
HOST_LIBS += -lgdcmMSFF -lgdcmDSED -lgdcmCommon
# C++ objects in the archive need the C++ runtime when a C program links it.
HOST_LIBS += $(if $(HOST_CXX_SRCS),-lstdc++)
HOST_CXXFLAGS := -std=c++17 $(OPT) -g -Wall -Wextra -D_GNU_SOURCE -Isrc -Ihost-sim $(HOST_GDCM_CXXFLAGS) $(SANFLAGS)
HOST_LINK := $(if $(HOST_CXX_SRCS),$(CXX),$(CC))

$(BUILD)/host/%.o: host-sim/%.c $(HOST_HDRS) $(wildcard src/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) $(HOST_PKG_CFLAGS) -pthread -c $< -o $@

$(BUILD)/host/%.o: host-sim/%.cc $(HOST_HDRS)
	@mkdir -p $(dir $@)
	$(CXX) $(HOST_CXXFLAGS) -c $< -o $@

$(BUILD)/qvr: $(HOST_OBJS) $(CORE_LIB)
	$(HOST_LINK) $(HOST_LDFLAGS) $(HOST_OBJS) $(CORE_LIB) $(HOST_LIBS) -o $@

$(HOST_LIB): $(filter-out $(BUILD)/host/cli/main.o,$(HOST_OBJS))
	rm -f $@ && ar rcs $@ $^

# The built-in Marschner-Lobb volume, an oblique view, shaded (Blinn-Phong, central-difference
# gradients, the headlight), with the render statistics.
demo: $(BUILD)/qvr
	$(BUILD)/qvr render --demo ml41 --tf vtk-ramp --azimuth 30 --elevation 20 --size 256x256 \
	  --shade -o demo.png --stats
	@echo "wrote demo.png"

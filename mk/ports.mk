# mk/ports.mk - ports, cross builds and the nine-target tests (owner: ports helper, issue 3).
#
#   make TARGET=cortex-m4f     cross-build the core and the firmware test images for one target
#                              (x86-64 aarch64 armhf s390x powerpc cortex-m4f cortex-m3 cortex-m0 rv32imc)
#   make targets               the same for all nine
#   make test-targets          golden scenes on all nine targets, byte-compared with the x86-64 host
#   make test-integer-only     no floating point in the core: soft-float M0/M3 objects reference no
#                              FP helper or libm; host cores built -mgeneral-regs-only have no FP insns
#   make test-matrix           every feature configuration built for every target, tested on the host
#   make size                  flash/RAM table per target and feature set, plus qvr_mem_required
#                              (printed, and written into port/README.md)
#   make bench-targets         instructions per frame and per sample on every emulated target
#                              (printed, and written into port/README.md; about 15 minutes)
#
# Everything lands in $(BUILD)/targets/<target>/<config>/. Target builds never use SANFLAGS (the
# sanitizers exist on the host only); the x86-64 "target" is the host build of the same test image.

PORT_TARGETS := x86-64 aarch64 armhf s390x powerpc cortex-m4f cortex-m3 cortex-m0 rv32imc
PORT_BAREMETAL := cortex-m4f cortex-m3 cortex-m0 rv32imc
TGT := $(BUILD)/targets
TGT_TOOLS := $(TGT)/tools
TGT_VOL := $(TGT)/vol
# Per-run QEMU limit: every image finishes in well under a second; a crashed or hung one must not
# stall the suite (a locked-up Cortex-M spins until killed).
PORT_TIMEOUT ?= 60

# ---- toolchains and flags per target --------------------------------------------------------
TCC_x86-64     := gcc
TCC_aarch64    := aarch64-linux-gnu-gcc
TCC_armhf      := arm-linux-gnueabihf-gcc
TCC_s390x      := s390x-linux-gnu-gcc
TCC_powerpc    := powerpc-linux-gnu-gcc
TCC_cortex-m4f := arm-none-eabi-gcc
TCC_cortex-m3  := arm-none-eabi-gcc
TCC_cortex-m0  := arm-none-eabi-gcc
TCC_rv32imc    := riscv64-unknown-elf-gcc

# The x86-64 build is the host's: under SAN=1 it runs with ASan and UBSan like the rest of the suite.
TARCH_x86-64     := $(SANFLAGS)
TARCH_cortex-m4f := -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16
TARCH_cortex-m3  := -mcpu=cortex-m3 -mthumb -mfloat-abi=soft
TARCH_cortex-m0  := -mcpu=cortex-m0 -mthumb -mfloat-abi=soft
# -misa-spec=2.2 keeps the CSR instructions (rdcycle) in rv32imc; rv32imc_zicsr would pick a
# 64-bit multilib and fail to link.
TARCH_rv32imc    := -march=rv32imc -mabi=ilp32 -misa-spec=2.2 -mcmodel=medany

TKIND_x86-64 := hosted
TKIND_aarch64 := hosted
TKIND_armhf := hosted
TKIND_s390x := hosted
TKIND_powerpc := hosted
TKIND_cortex-m4f := cortex-m
TKIND_cortex-m3 := cortex-m
TKIND_cortex-m0 := cortex-m
TKIND_rv32imc := riscv

TBOARD_cortex-m4f := mps2
TBOARD_cortex-m3  := mps2
TBOARD_cortex-m0  := microbit
# PORT_RAM_BYTES: the board's whole RAM; tests/targets/target_test.c leaves out the 2D-TF calls
# where a 2D TF's table alone cannot fit (the scene is skipped for its memory either way).
TDEFS_cortex-m0   := -DPORT_CPU_HZ=16000000u -DPORT_RAM_BYTES=16384u

# How each target's program is run (hosted: a command prefix; bare metal: QEMU up to -kernel).
TRUN_x86-64  :=
TRUN_aarch64 := qemu-aarch64 -L /usr/aarch64-linux-gnu
TRUN_armhf   := qemu-arm -L /usr/arm-linux-gnueabihf
TRUN_s390x   := qemu-s390x -L /usr/s390x-linux-gnu
TRUN_powerpc := qemu-ppc -L /usr/powerpc-linux-gnu
QEMU_SEMI := -nographic -monitor none -semihosting-config enable=on,target=native
TRUN_cortex-m4f := qemu-system-arm -M mps2-an386 $(QEMU_SEMI) -serial none -kernel
TRUN_cortex-m3  := qemu-system-arm -M mps2-an385 $(QEMU_SEMI) -serial none -kernel
TRUN_cortex-m0  := qemu-system-arm -M microbit $(QEMU_SEMI) -serial none -kernel
TRUN_rv32imc    := qemu-system-riscv32 -M virt -bios none $(QEMU_SEMI) -serial stdio -kernel

PORT_SRCS_hosted   := port/host/port_host.c
PORT_SRCS_common   := port/common/semihost.c port/common/port_semihost_frames.c port/common/mini_libc.c
PORT_SRCS_cortex-m := port/cortex-m/startup.c port/cortex-m/port_cortex_m.c port/common/semihost_arm.S $(PORT_SRCS_common)
PORT_SRCS_riscv    := port/riscv-virt/crt0.S port/riscv-virt/port_riscv_virt.c port/common/semihost_riscv.S $(PORT_SRCS_common)

TLD_hosted   :=
TLD_cortex-m  = -nostdlib -nostartfiles -Wl,--gc-sections -T port/cortex-m/cortex-m.ld -Lport/cortex-m/$(TBOARD_$(1)) -lgcc
TLD_riscv    := -Wl,--no-warn-rwx-segments -nostdlib -nostartfiles -Wl,--gc-sections -T port/riscv-virt/riscv-virt.ld -lgcc
TLDDEPS_cortex-m := port/cortex-m/cortex-m.ld port/cortex-m/mps2/board_memory.ld port/cortex-m/microbit/board_memory.ld
TLDDEPS_riscv := port/riscv-virt/riscv-virt.ld
TFREE_hosted   := -D_GNU_SOURCE
TFREE_cortex-m := -ffreestanding -fno-builtin
TFREE_riscv    := -ffreestanding -fno-builtin

# ---- feature configurations (the build matrix) ----------------------------------------------
PORT_FEATURES := U16 CELL VBUFFER MIP SABELLA SABELLA_MAP B2F PERSPECTIVE DITHER PREINT REFINE SPLAT HSPLAT SHADE TF2D
# Configuration names are the feature's in lower case, underscores as dashes (no-sabella-map).
lc = $(shell echo $(1) | tr A-Z_ a-z-)
MATRIX_CONFIGS := default minimal $(foreach f,$(PORT_FEATURES),no-$(call lc,$(f)))
CFGDEF_default :=
CFGDEF_minimal := $(foreach f,$(PORT_FEATURES),-DQVR_ENABLE_$(f)=0)
$(foreach f,$(PORT_FEATURES),$(eval CFGDEF_no-$(call lc,$(f)) := -DQVR_ENABLE_$(f)=0))
# The hierarchy needs the flat splatter (src/qvr_config.h): no-splat leaves out both; HSPLAT=1 with
# SPLAT=0 is not a configuration.
CFGDEF_no-splat := -DQVR_ENABLE_SPLAT=0 -DQVR_ENABLE_HSPLAT=0
# 2D TFs need shading's gradients (src/qvr_config.h): no-shade leaves out both; no-tf2d keeps
# shading and scattering.
CFGDEF_no-shade := -DQVR_ENABLE_SHADE=0 -DQVR_ENABLE_TF2D=0
# Sabella's quantities and colour mapping need the method (src/qvr_config.h): no-sabella leaves out
# both; no-sabella-map keeps the method's grey image.
CFGDEF_no-sabella := -DQVR_ENABLE_SABELLA=0 -DQVR_ENABLE_SABELLA_MAP=0
# The V-buffer integrates the cell scheme's segments (src/qvr_config.h: QVR_ENABLE_VBUFFER follows
# QVR_ENABLE_CELL and needs it): no-cell leaves out both; no-vbuffer keeps the cell scheme.
CFGDEF_no-cell := -DQVR_ENABLE_CELL=0 -DQVR_ENABLE_VBUFFER=0
# Footprint builds (make size): -Os, all features, and the ray caster alone (uniform scheme,
# emission-absorption, front to back, orthographic, u8: the minimal set).
# os-no-preint and os-no-refine: all features but one, so that the difference to os-full is that
# feature's flash (QVR_ENABLE_PREINT, QVR_ENABLE_REFINE; their RAM is in qvr_mem_required).
# os-raycast-prebuilt: the ray caster alone for volumes that bring their min-max blocks
# (qvr export-c --blocks), without the builder (QVR_ENABLE_BLOCK_BUILD=0).
# Splatting (issue 11): os-splat is the ray caster alone plus the flat splatter (QVR_ENABLE_SPLAT:
# its flash is os-splat - os-raycast), os-hsplat that plus the hierarchy (QVR_ENABLE_HSPLAT: its
# flash is os-hsplat - os-splat); os-no-splat is all features but both (os-full - os-no-splat:
# splatting's share of the full build). Their RAM is in qvr_mem_required (the "mem" lines).
# Shading (issue 12): os-shade is the ray caster alone plus gradients, Blinn-Phong shading and
# scattering (QVR_ENABLE_SHADE: its flash is os-shade - os-raycast), os-tf2d that plus the 2D TFs
# (QVR_ENABLE_TF2D: its flash is os-tf2d - os-shade). Their RAM (precomputed normals, the light
# grid, the 2D TF's tables) is in qvr_mem_required (the "mem shade-*" lines).
# Sabella's quantities (issue 13): os-sabella is the ray caster alone plus the Sabella method's grey
# image (QVR_ENABLE_SABELLA: its flash is os-sabella - os-raycast), os-sabella-map that plus the
# per-ray quantities M, D, C, S, I, the QVR_PIXEL_SABELLA_Q format, the HSV mapping and
# qvr_sabella_remap (QVR_ENABLE_SABELLA_MAP: its flash is os-sabella-map - os-sabella). Their RAM
# (a mapped strip, a strip of records, a whole frame of records) is in the "mem sabella-*" lines.
# The V-buffer (issue 14): os-cell is the ray caster alone plus the cell scheme (QVR_ENABLE_CELL,
# the V-buffer off), os-vbuffer that plus the V-buffer (QVR_ENABLE_VBUFFER: its flash is
# os-vbuffer - os-cell). Its RAM is QVR_VBUFFER_PIXEL_BYTES (112) per pixel of a band
# (cfg.vbuffer_rows rows; the whole frame for 0) on top of the cell scheme's, in qvr_mem_required
# (the "mem vbuffer-*" lines).
SIZE_CONFIGS := os-full os-raycast os-raycast-prebuilt os-no-preint os-no-refine os-splat os-hsplat os-no-splat \
                os-shade os-tf2d os-sabella os-sabella-map os-cell os-vbuffer
CFGDEF_os-full :=
CFGDEF_os-raycast := $(CFGDEF_minimal)
CFGDEF_os-raycast-prebuilt := $(CFGDEF_minimal) -DQVR_ENABLE_BLOCK_BUILD=0
CFGDEF_os-no-preint := -DQVR_ENABLE_PREINT=0
CFGDEF_os-no-refine := -DQVR_ENABLE_REFINE=0
CFGDEF_os-splat := $(filter-out -DQVR_ENABLE_SPLAT=0,$(CFGDEF_minimal))
CFGDEF_os-hsplat := $(filter-out -DQVR_ENABLE_SPLAT=0 -DQVR_ENABLE_HSPLAT=0,$(CFGDEF_minimal))
CFGDEF_os-no-splat := -DQVR_ENABLE_SPLAT=0 -DQVR_ENABLE_HSPLAT=0
CFGDEF_os-shade := $(filter-out -DQVR_ENABLE_SHADE=0,$(CFGDEF_minimal))
CFGDEF_os-tf2d := $(filter-out -DQVR_ENABLE_SHADE=0 -DQVR_ENABLE_TF2D=0,$(CFGDEF_minimal))
CFGDEF_os-sabella := $(filter-out -DQVR_ENABLE_SABELLA=0,$(CFGDEF_minimal))
CFGDEF_os-sabella-map := $(filter-out -DQVR_ENABLE_SABELLA=0 -DQVR_ENABLE_SABELLA_MAP=0,$(CFGDEF_minimal))
CFGDEF_os-cell := $(filter-out -DQVR_ENABLE_CELL=0,$(CFGDEF_minimal))
CFGDEF_os-vbuffer := $(filter-out -DQVR_ENABLE_CELL=0 -DQVR_ENABLE_VBUFFER=0,$(CFGDEF_minimal))
CFGOPT_os-full := -Os
CFGOPT_os-raycast := -Os
CFGOPT_os-raycast-prebuilt := -Os
CFGOPT_os-no-preint := -Os
CFGOPT_os-no-refine := -Os
CFGOPT_os-splat := -Os
CFGOPT_os-hsplat := -Os
CFGOPT_os-no-splat := -Os
CFGOPT_os-shade := -Os
CFGOPT_os-tf2d := -Os
CFGOPT_os-sabella := -Os
CFGOPT_os-sabella-map := -Os
CFGOPT_os-cell := -Os
CFGOPT_os-vbuffer := -Os
# u16 volumes with a 256-interval TF table: the default 4096 intervals need 66 KB of tables, more
# than the micro:bit's 16 KiB RAM, so the u16 scenes also run in this configuration everywhere.
CFGDEF_tf16-8 := -DQVR_TF16_LOG2=8
ALL_CONFIGS := $(MATRIX_CONFIGS) $(SIZE_CONFIGS) tf16-8
# The runs of make test-targets, CONFIG:VOLUME each. os-full (-Os instead of -O2) checks that the
# frames do not depend on the optimisation level either.
TARGET_RUNS = $(foreach v,$(VOLSETS),default:$(v)) tf16-8:ml41u16 os-full:brain64
TOPT_DEFAULT := -O2
# The micro:bit builds everything at -Os: its 256 KiB of flash hold the brain64 image (160 KiB of
# voxels) with the whole core only at -Os (with splatting the -O2 core is about 94 KB and the image
# overflows the flash by 16.6 KB; at -Os it leaves 24 KB). Its frames are still compared with the
# x86-64 -O2 build's, so the optimisation-level check covers it too.
TOPT_cortex-m0 := -Os
# ... and with the whole core except Sabella's quantities and mapping: with them (20 KB at -Os,
# most of it the eight specialised quantity loops) the brain64 image overflows the flash by 23 KB.
# So its builds (every configuration but the two that measure the switch: TRIM_CONFIGS) leave
# QVR_ENABLE_SABELLA_MAP out, and tests/targets/run.sh lists those scenes as compiled out on this
# board (TRIMMED_TARGETS); os-sabella and os-sabella-map (the ray caster with Sabella: small
# enough) measure the switch on the M0.
# The V-buffer too (issue 14): with it and its scenes the brain64 image overflows the flash by
# 876 bytes (the V-buffer is about 5 KB at -Os), and the micro:bit could not run one of its
# scenes anyway: they need the cell scheme's tables, which alone are more than its 11.8 KB of
# working memory. os-cell and os-vbuffer measure the switch on the M0.
TFEAT_cortex-m0 := -DQVR_ENABLE_SABELLA_MAP=0 -DQVR_ENABLE_VBUFFER=0
TRIMMED_TARGETS := cortex-m0
TRIM_CONFIGS = $(filter-out os-sabella os-sabella-map os-cell os-vbuffer,$(ALL_CONFIGS))
# Target builds are quiet (there are hundreds of them); V=1 shows the commands.
PORT_Q := $(if $(filter 1,$(V)),,@)

# The core's sources (mk/core.mk).
PORT_CORE_SRCS := $(CORE_SRCS)
# tests/targets/scenes.c is compiled once per volume (obj/scenes/VOLUME.o, -DTARGET_SCENES_ONLY
# -DTARGET_SCENES_VOLUME): each image carries only its own volume's scenes, a third of the table
# (the micro:bit's flash holds the brain64 volume, the core and the test image at -Os).
PORT_APP_SRCS := tests/targets/target_test.c
PORT_APP_HDRS := tests/targets/scenes.h port/port.h port/common/semihost.h port/common/stack_paint.h $(wildcard src/*.h)
VOLSETS := ml41 ml41u16 brain64
# Warnings of the target builds (mk/core.mk's set without -Wconversion, whose findings the host
# build already reports once).
PORT_WARN := -Wall -Wextra -Wshadow

# ---- host tools: demo2raw (the host program's own demo generator) ---------------------------
$(TGT_TOOLS) $(TGT_VOL):
	mkdir -p $@

$(TGT_TOOLS)/demo2raw: tools/demo2raw.c host-sim/io/demo_volumes.c host-sim/io/demo_volumes.h | $(TGT_TOOLS)
	gcc -std=c11 -O2 -Wall -Wextra -D_GNU_SOURCE -Isrc -Ihost-sim tools/demo2raw.c host-sim/io/demo_volumes.c -lm -o $@

$(TGT_TOOLS)/framecmp: tests/targets/framecmp.c | $(TGT_TOOLS)
	gcc -std=c11 -O2 -Wall -Wextra $< -o $@

INSN_PLUGIN := $(TGT_TOOLS)/libinsn_count.so
$(INSN_PLUGIN): tests/targets/insn_count.c tests/targets/qemu_plugin_v1.h | $(TGT_TOOLS)
	gcc -std=c11 -O2 -Wall -Wextra -shared -fPIC $< -o $@

# ---- the volumes compiled into the firmware (generated on the host, identical for all) -------
# `qvr export-c` writes VOL.c and VOL.h (symbol test_volume, its name string test_volume_name
# from --label, the voxel values x fastest). They depend on the sources that decide their
# content, not on the whole host program (order-only), so that relinking build/qvr does not
# recompile every target's volume objects.
PORT_EXPORT_SRCS := host-sim/cli/cmd_export_c.c host-sim/io/volume_write.c host-sim/io/resample.c \
                    host-sim/io/volume_io.c
$(TGT_VOL)/ml41.raw: $(TGT_TOOLS)/demo2raw | $(TGT_VOL)
	$(TGT_TOOLS)/demo2raw ml41 $@ >/dev/null
$(TGT_VOL)/ml41.c: $(TGT_VOL)/ml41.raw $(PORT_EXPORT_SRCS) | $(BUILD)/qvr
	$(BUILD)/qvr export-c $< --dims 41,41,41 --name test_volume --label ml41 -o $@ >/dev/null
# u16 test scenes: the u8 values widened, v * 257 (255 -> 65535).
$(TGT_VOL)/ml41u16.c: $(TGT_VOL)/ml41.raw $(PORT_EXPORT_SRCS) | $(BUILD)/qvr
	$(BUILD)/qvr export-c $< --dims 41,41,41 --to-u16 --name test_volume --label ml41u16 -o $@ >/dev/null
$(TGT_VOL)/brainsmall.den: tests/targets/fetch_brainsmall.sh | $(TGT_VOL)
	tests/targets/fetch_brainsmall.sh $@
# brainsmall.den 128x128x84 without its two faintest slices at each end (z 2..81: mean values 2-3
# of 255, scanner noise), averaged 2x2x2 (box filter, rounded half up) -> 64x64x40, spacing 2
# (160 KiB: the micro:bit's 256 KiB flash holds it with the test image and the core).
$(TGT_VOL)/brain64.c: $(TGT_VOL)/brainsmall.den $(PORT_EXPORT_SRCS) | $(BUILD)/qvr
	$(BUILD)/qvr export-c $< --dims 128,128,84 --offset 62 --crop 0,0,2,128,128,82 --resample 64,64,40 --filter box \
	  --name test_volume --label brain64 --max-bytes 262144 -o $@ >/dev/null

.SECONDARY: $(TGT_VOL)/ml41.raw $(TGT_VOL)/brainsmall.den $(foreach v,$(VOLSETS),$(TGT_VOL)/$(v).c)

# ---- per (target, config) rules ---------------------------------------------------------------
# $(1) target, $(2) config. Objects: $(TGT)/$(1)/$(2)/obj/<source path>.o
define PORT_TARGET_RULES
TCFLAGS_$(1)_$(2) := $(TARCH_$(1)) $$(or $(CFGOPT_$(2)),$(TOPT_$(1)),$(TOPT_DEFAULT)) -g -ffunction-sections -fdata-sections $(TDEFS_$(1)) $(CFGDEF_$(2)) $(if $(filter $(2),$(TRIM_CONFIGS)),$(TFEAT_$(1)))
TCORE_OBJS_$(1)_$(2) := $$(patsubst %.c,$(TGT)/$(1)/$(2)/obj/%.o,$$(PORT_CORE_SRCS))
TPORT_OBJS_$(1)_$(2) := $$(patsubst %,$(TGT)/$(1)/$(2)/obj/%.o,$$(basename $$(PORT_SRCS_$(TKIND_$(1)))))
TAPP_OBJS_$(1)_$(2) := $$(patsubst %.c,$(TGT)/$(1)/$(2)/obj/%.o,$(PORT_APP_SRCS))

# The core: freestanding C99 as mk/core.mk builds it, with the target's flags and configuration.
$(TGT)/$(1)/$(2)/obj/src/%.o: src/%.c $$(wildcard src/*.h)
	@mkdir -p $$(@D)
	$(PORT_Q)$(TCC_$(1)) -std=c99 $$(TCFLAGS_$(1)_$(2)) $(PORT_WARN) -ffreestanding -fno-builtin -Isrc -c $$< -o $$@
# Port, test image and volumes.
$(TGT)/$(1)/$(2)/obj/%.o: %.c $(PORT_APP_HDRS)
	@mkdir -p $$(@D)
	$(PORT_Q)$(TCC_$(1)) -std=c11 $$(TCFLAGS_$(1)_$(2)) $(PORT_WARN) $(TFREE_$(TKIND_$(1))) -DQVR_TARGET_NAME='"$(1)"' -Isrc -Iport -Iport/common -Itests/targets -c $$< -o $$@
$(TGT)/$(1)/$(2)/obj/scenes/%.o: tests/targets/scenes.c $(PORT_APP_HDRS)
	@mkdir -p $$(@D)
	$(PORT_Q)$(TCC_$(1)) -std=c11 $$(TCFLAGS_$(1)_$(2)) $(PORT_WARN) $(TFREE_$(TKIND_$(1))) -DTARGET_SCENES_ONLY -DTARGET_SCENES_$$* -Isrc -Iport -Iport/common -Itests/targets -c $$< -o $$@
$(TGT)/$(1)/$(2)/obj/%.o: %.S
	@mkdir -p $$(@D)
	$(PORT_Q)$(TCC_$(1)) $(TARCH_$(1)) -c $$< -o $$@
$(TGT)/$(1)/$(2)/obj/vol/%.o: $(TGT_VOL)/%.c src/qvr.h
	@mkdir -p $$(@D)
	$(PORT_Q)$(TCC_$(1)) -std=c11 $$(TCFLAGS_$(1)_$(2)) $(TFREE_$(TKIND_$(1))) -Isrc -c $$< -o $$@

$(TGT)/$(1)/$(2)/libqvr.a: $$(TCORE_OBJS_$(1)_$(2))
	$(PORT_Q)rm -f $$@ && $(patsubst %gcc,%ar,$(TCC_$(1))) rcs $$@ $$^

$(TGT)/$(1)/$(2)/qvr_test_%.elf: $$(TAPP_OBJS_$(1)_$(2)) $(TGT)/$(1)/$(2)/obj/scenes/%.o $$(TPORT_OBJS_$(1)_$(2)) $(TGT)/$(1)/$(2)/obj/vol/%.o $(TGT)/$(1)/$(2)/libqvr.a $(TLDDEPS_$(TKIND_$(1)))
	$(PORT_Q)$(TCC_$(1)) $(TARCH_$(1)) -g -o $$@ $$(TAPP_OBJS_$(1)_$(2)) $(TGT)/$(1)/$(2)/obj/scenes/$$*.o $(TGT)/$(1)/$(2)/obj/vol/$$*.o $$(TPORT_OBJS_$(1)_$(2)) $(TGT)/$(1)/$(2)/libqvr.a $(call TLD_$(TKIND_$(1)),$(1)) -Wl,-Map=$$@.map

TIMAGES_$(1)_$(2) := $(foreach v,$(VOLSETS),$(TGT)/$(1)/$(2)/qvr_test_$(v).elf)
.SECONDARY: $$(TCORE_OBJS_$(1)_$(2)) $$(TPORT_OBJS_$(1)_$(2)) $$(TAPP_OBJS_$(1)_$(2)) $(foreach v,$(VOLSETS),$(TGT)/$(1)/$(2)/obj/vol/$(v).o $(TGT)/$(1)/$(2)/obj/scenes/$(v).o)
endef

$(foreach t,$(PORT_TARGETS),$(foreach c,$(ALL_CONFIGS),$(eval $(call PORT_TARGET_RULES,$(t),$(c)))))

.PHONY: targets test-targets test-integer-only test-matrix size bench-targets $(addprefix target-,$(PORT_TARGETS))
$(foreach t,$(PORT_TARGETS),$(eval target-$(t): $$(TIMAGES_$(t)_default)))
targets: $(addprefix target-,$(PORT_TARGETS))

# `make TARGET=cortex-m4f` builds that target instead of the host program.
ifdef TARGET
ifeq ($(filter $(TARGET),$(PORT_TARGETS)),)
$(error TARGET=$(TARGET) is not one of: $(PORT_TARGETS))
endif
.DEFAULT_GOAL := target-$(TARGET)
endif

# Shell snippets the scripts use to run one target's program.
port_run_env = $(foreach t,$(PORT_TARGETS),TRUN_$(subst -,_,$(t))='$(TRUN_$(t))' TKIND_$(subst -,_,$(t))=$(TKIND_$(t)))

# ---- make test-targets ----------------------------------------------------------------------
TARGET_RUN_IMAGES := $(foreach t,$(PORT_TARGETS),$(foreach r,$(TARGET_RUNS),$(TGT)/$(t)/$(firstword $(subst :, ,$(r)))/qvr_test_$(lastword $(subst :, ,$(r))).elf))
test-targets: $(TARGET_RUN_IMAGES) $(TGT_TOOLS)/framecmp $(TGT)/port_template.o
	@env $(port_run_env) PORT_TIMEOUT=$(PORT_TIMEOUT) TRIMMED_TARGETS="$(TRIMMED_TARGETS)" sh tests/targets/run.sh $(TGT) "$(TARGET_RUNS)" $(TGT_TOOLS)/framecmp "$(PORT_TARGETS)"
# The copyable template port must keep compiling against port.h.
$(TGT)/port_template.o: port/port_template.c port/port.h
	@mkdir -p $(@D)
	arm-none-eabi-gcc -std=c11 -mcpu=cortex-m4 -mthumb -Wall -Wextra -Werror -Iport -c $< -o $@
TEST_TARGETS += test-targets

# ---- make test-integer-only -----------------------------------------------------------------
# Soft-float Cortex-M0/M3 core objects, and host cores built with -mgeneral-regs-only.
INTONLY_DIR := $(TGT)/integer-only
INTONLY_X86_OBJS := $(patsubst %.c,$(INTONLY_DIR)/x86-64/%.o,$(PORT_CORE_SRCS))
INTONLY_A64_OBJS := $(patsubst %.c,$(INTONLY_DIR)/aarch64/%.o,$(PORT_CORE_SRCS))
$(INTONLY_DIR)/x86-64/%.o: %.c $(wildcard src/*.h)
	@mkdir -p $(@D)
	gcc -std=c99 -O2 -mgeneral-regs-only -ffreestanding -fno-builtin -Isrc -c $< -o $@
$(INTONLY_DIR)/aarch64/%.o: %.c $(wildcard src/*.h)
	@mkdir -p $(@D)
	aarch64-linux-gnu-gcc -std=c99 -O2 -mgeneral-regs-only -ffreestanding -fno-builtin -Isrc -c $< -o $@
test-integer-only: $(TCORE_OBJS_cortex-m0_default) $(TCORE_OBJS_cortex-m3_default) $(TCORE_OBJS_cortex-m0_os-full) $(INTONLY_X86_OBJS) $(INTONLY_A64_OBJS)
	@sh tests/targets/check_integer_only.sh \
	  "$(TCORE_OBJS_cortex-m0_default) $(TCORE_OBJS_cortex-m0_os-full)" "$(TCORE_OBJS_cortex-m3_default)" \
	  "$(INTONLY_X86_OBJS)" "$(INTONLY_A64_OBJS)"
TEST_TARGETS += test-integer-only

# ---- make test-matrix -----------------------------------------------------------------------
# Under SAN=1 the cross builds would only repeat the normal pass's (sanitizers exist on the host
# alone), so the matrix is then built and run for x86-64 only, with ASan and UBSan.
MATRIX_TARGETS := $(if $(filter 1,$(SAN)),x86-64,$(PORT_TARGETS))
MATRIX_LIBS := $(foreach t,$(MATRIX_TARGETS),$(foreach c,$(MATRIX_CONFIGS),$(TGT)/$(t)/$(c)/libqvr.a))
MATRIX_HOST_IMAGES := $(foreach c,$(MATRIX_CONFIGS),$(TIMAGES_x86-64_$(c)))
# The bare-metal images link the whole core for every configuration (catches a feature set that
# does not link); the hosted cross targets build the library.
MATRIX_FW_IMAGES := $(foreach t,$(filter $(PORT_BAREMETAL),$(MATRIX_TARGETS)),$(foreach c,$(MATRIX_CONFIGS),$(TIMAGES_$(t)_$(c))))
test-matrix: $(MATRIX_LIBS) $(MATRIX_HOST_IMAGES) $(MATRIX_FW_IMAGES)
	@sh tests/targets/matrix.sh $(TGT) "$(MATRIX_CONFIGS)" "$(VOLSETS)" "$(MATRIX_TARGETS)"
TEST_TARGETS += test-matrix

# CI builds everything with -j2 before the (serial) test run: add the port builds to test-build.
test-build: targets $(TARGET_RUN_IMAGES) $(TGT)/port_template.o $(TGT_TOOLS)/framecmp $(MATRIX_LIBS) $(MATRIX_HOST_IMAGES) $(MATRIX_FW_IMAGES) \
            $(TCORE_OBJS_cortex-m0_os-full) $(INTONLY_X86_OBJS) $(INTONLY_A64_OBJS)

# ---- make size ------------------------------------------------------------------------------
SIZE_IMAGES := $(foreach t,$(PORT_BAREMETAL),$(foreach c,$(SIZE_CONFIGS),$(TIMAGES_$(t)_$(c))))
SIZE_LIBS := $(foreach t,$(PORT_TARGETS),$(foreach c,$(SIZE_CONFIGS),$(TGT)/$(t)/$(c)/libqvr.a))
size: $(SIZE_LIBS) $(SIZE_IMAGES) $(TIMAGES_cortex-m4f_default) $(TIMAGES_x86-64_default)
	@env $(port_run_env) PORT_TIMEOUT=$(PORT_TIMEOUT) sh tests/targets/size.sh $(TGT) "$(PORT_TARGETS)" "$(SIZE_CONFIGS)" "$(VOLSETS)"
	@sh tests/targets/readme_section.sh port/README.md size $(TGT)/size.md && echo "size: port/README.md updated"

# ---- make bench-targets ---------------------------------------------------------------------
bench-targets: targets $(INSN_PLUGIN)
	@env $(port_run_env) PORT_TIMEOUT=$(PORT_TIMEOUT) TRIMMED_TARGETS="$(TRIMMED_TARGETS)" sh tests/targets/bench.sh $(TGT) $(INSN_PLUGIN) "$(PORT_TARGETS)" "$(VOLSETS)"
	@sh tests/targets/readme_section.sh port/README.md bench $(TGT)/bench-targets.md && echo "bench-targets: port/README.md updated"

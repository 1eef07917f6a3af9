#!/bin/sh
# check_integer_only.sh "M0_OBJS" "M3_OBJS" "X86_OBJS" "AARCH64_OBJS" - proves the core integer-only.
#  1. Cortex-M0 and M3 core objects, built -mfloat-abi=soft, must not reference any floating-point
#     helper (__aeabi_f*, __aeabi_d*, __aeabi_*2f/2d, the generic __*sf*/__*df* names) nor a libm
#     function: with soft float, every float or double operation becomes such a call.
#  2. Host cores built with -mgeneral-regs-only (x86-64 and aarch64: the compiler refuses any FP
#     code then; the build failing is the first line of defence) must contain no FP/SIMD
#     instruction in their disassembly.
# Before trusting the checks, each is run on a canary that does use floating point and must be
# caught, so a broken pattern cannot pass silently. Prints the helpers the core does call.
set -u
M0=$1 M3=$2 X86=$3 A64=$4
fail=0
tmp=${TMPDIR:-/tmp}/qvr-intonly.$$
mkdir -p "$tmp"
trap 'rm -rf "$tmp"' EXIT

FP_HELPER='^(__aeabi_[fd].*|__aeabi_[a-z0-9]*2[fd]|__(add|sub|mul|div|neg|cmp|eq|ne|lt|le|gt|ge|unord|fix|fixuns|float|floatun|extend|trunc|pow|powi)[a-z]*[sdtx]f[0-9]?)$'
LIBM='^(sin|cos|tan|asin|acos|atan|atan2|sinh|cosh|tanh|exp|exp2|expm1|log|log2|log10|log1p|pow|sqrt|cbrt|hypot|floor|ceil|round|lround|llround|rint|lrint|nearbyint|trunc|fmod|remainder|fabs|ldexp|frexp|modf|fmin|fmax|fma|copysign|nan)[fl]?$'

# arm_refs OBJS: the undefined symbols that are FP helpers or libm functions.
arm_refs() {
    for o in $1; do
        arm-none-eabi-nm -u "$o" | awk '{ print $NF }' | grep -E "$FP_HELPER|$LIBM" | sed "s|^|$(basename "$o"): |"
    done
}
# x86_fp OBJS / a64_fp OBJS: disassembly lines with FP/SIMD instructions.
x86_fp() {
    for o in $1; do
        objdump -d --no-show-raw-insn "$o" | awk -F'\t' 'NF >= 2 { print $2 }' |
            grep -E '%[xyz]mm|%st|mxcsr|^f[a-z]+|^(cvt|movs[sd]|movap|movup|pxor|add[sp][sd]|mul[sp][sd])' | sed "s|^|$(basename "$o"): |"
    done
}
a64_fp() {
    for o in $1; do
        aarch64-linux-gnu-objdump -d --no-show-raw-insn "$o" | awk -F'\t' 'NF >= 2 { ops = $3; if ($2 ~ /^(b|bl|b\..*|cbn?z|tbn?z|adrp?)$/) ops = ""; print $2 " " ops }' |
            grep -E '(^|[ ,\[])[bhsdqv][0-9]+([ ,.\]]|$)|^f[a-z]+|^[su]cvtf' | sed "s|^|$(basename "$o"): |"
    done
}

# ---- canaries: code with floating point must be caught by every check ----
cat >"$tmp/canary.c" <<'C'
double canary_scale(int x) { return x * 0.5 + 1.0; }
float canary_mix(float a, int b) { return a * (float)b; }
C
arm-none-eabi-gcc -mcpu=cortex-m0 -mthumb -mfloat-abi=soft -O2 -c "$tmp/canary.c" -o "$tmp/canary_m0.o"
gcc -O2 -c "$tmp/canary.c" -o "$tmp/canary_x86.o"
aarch64-linux-gnu-gcc -O2 -c "$tmp/canary.c" -o "$tmp/canary_a64.o"
for check in "arm_refs $tmp/canary_m0.o" "x86_fp $tmp/canary_x86.o" "a64_fp $tmp/canary_a64.o"; do
    set -- $check
    if [ -z "$($1 "$2")" ]; then
        echo "test-integer-only: FAIL: the $1 check misses the floating point of a canary object"
        fail=1
    fi
done
[ $fail -eq 0 ] && echo "test-integer-only: canaries with floating point are caught by all three checks"

# ---- the core ----
for set in "cortex-m0:$M0" "cortex-m3:$M3"; do
    name=${set%%:*} objs=${set#*:}
    bad=$(arm_refs "$objs")
    if [ -n "$bad" ]; then
        echo "test-integer-only: FAIL: $name soft-float core objects reference floating point:"
        echo "$bad" | sed 's/^/  /'
        fail=1
    else
        helpers=$(for o in $objs; do arm-none-eabi-nm -u "$o" | awk '{ print $NF }'; done | grep '^__' | sort -u | tr '\n' ' ')
        echo "test-integer-only: $name (-mfloat-abi=soft): $(echo $objs | wc -w) objects, no FP helper or libm reference (libgcc helpers used: ${helpers:-none})"
    fi
done
bad=$(x86_fp "$X86")
if [ -n "$bad" ]; then
    echo "test-integer-only: FAIL: x86-64 core (-mgeneral-regs-only) has FP/SIMD instructions:"
    echo "$bad" | head -20 | sed 's/^/  /'
    fail=1
else
    echo "test-integer-only: x86-64 core built with -mgeneral-regs-only: $(echo $X86 | wc -w) objects, no FP/SIMD instruction"
fi
bad=$(a64_fp "$A64")
if [ -n "$bad" ]; then
    echo "test-integer-only: FAIL: aarch64 core (-mgeneral-regs-only) has FP/SIMD instructions:"
    echo "$bad" | head -20 | sed 's/^/  /'
    fail=1
else
    echo "test-integer-only: aarch64 core built with -mgeneral-regs-only: $(echo $A64 | wc -w) objects, no FP/SIMD instruction"
fi
exit $fail

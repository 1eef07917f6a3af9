#!/usr/bin/env bash
# tests/bad-input/run.sh QVR_BINARY [WORKDIR] - the bad-input corpus runner (tests/bad-input/README.md).
#
# For every tests/bad-input/<format>/: runs its make-cases.sh into WORKDIR/cases/<format>/ when
# there is one, then, for each case (a <case>.expect, committed or generated), runs the format's
# commands on the case file and requires of each: exit status 2, nothing on stdout, exactly one
# line on stderr, and no file left in the command's (empty) working folder. For `qvr info` the
# line must equal "qvr info: " + the expect text (@FILE@ replaced by the case's path); for the
# other commands it must start with "qvr CMD: " and contain the expect text. Prints PASS/FAIL per
# case with the reason, then the totals; exit 1 if a case failed.
# WORKDIR defaults to build/tests/bad-input; it is emptied first. BAD_INPUT_ONLY="tf nrrd" runs
# only those formats; BAD_INPUT_JOBS (default 2) cases run at once.
set -uo pipefail

if [ $# -lt 1 ] || [ $# -gt 2 ]; then
    echo "usage: $0 QVR_BINARY [WORKDIR]" >&2
    exit 2
fi
QVR=$(realpath "$1")
WORK=${2:-build/tests/bad-input}
HERE=$(cd "$(dirname "$0")" && pwd)
if [ ! -x "$QVR" ]; then
    echo "bad-input: $QVR is not an executable" >&2
    exit 2
fi
rm -rf "$WORK" && mkdir -p "$WORK" && WORK=$(realpath "$WORK")
TIMEOUT=${BAD_INPUT_TIMEOUT:-30}   # seconds per command: a hang is a failure, not a stuck CI

pass=0 fail=0
failed=()

# The case file of <dir>/<case>.expect: the one entry named <case> or <case>.<ext> other than
# .expect/.args; with several, the one not a data file of a pair (.img .raw .dat .zraw).
case_file() {
    local dir=$1 name=$2 cands=() e
    for e in "$dir/$name" "$dir/$name".*; do
        [ -e "$e" ] || continue
        case $e in *.expect|*.args) continue ;; esac
        cands+=("$e")
    done
    if [ ${#cands[@]} -gt 1 ]; then
        local keep=()
        for e in "${cands[@]}"; do
            case $e in *.img|*.raw|*.dat|*.zraw) ;; *) keep+=("$e") ;; esac
        done
        cands=("${keep[@]}")
    fi
    [ ${#cands[@]} -eq 1 ] && echo "${cands[0]}"
}

# check_run LABEL CMD EXACT EXPECT OUTDIR ARGV...: runs qvr ARGV in OUTDIR (empty) and checks
# the contract; prints the reason and returns 1 on failure.
check_run() {
    local label=$1 cmd=$2 exact=$3 expect=$4 out=$5
    shift 5
    local stdout=$out.stdout stderr=$out.stderr rc
    mkdir -p "$out"
    (cd "$out" && timeout "$TIMEOUT" "$QVR" "$@" > "$stdout" 2> "$stderr" < /dev/null)
    rc=$?
    local want="qvr $cmd: $expect"
    local lines
    lines=$(wc -l < "$stderr")
    if [ $rc -eq 124 ]; then
        echo "$label: timed out after ${TIMEOUT} s"; return 1
    elif [ $rc -ge 128 ]; then
        echo "$label: killed by signal $((rc - 128)): $(head -c 300 "$stderr" | tr '\n\r' '  ')"; return 1
    elif [ $rc -ne 2 ]; then
        echo "$label: exit status $rc, expected 2: $(head -c 300 "$stderr" | tr '\n\r' '  ')"; return 1
    fi
    if [ -s "$stdout" ]; then
        echo "$label: wrote to stdout: $(head -c 200 "$stdout" | tr '\n\r' '  ')"; return 1
    fi
    if [ "$lines" -ne 1 ] || [ "$(tail -c 1 "$stderr" | od -An -c | tr -d ' ')" != '\n' ]; then
        echo "$label: stderr is $lines lines, expected exactly one: $(head -c 300 "$stderr" | tr '\n\r' '|#')"
        return 1
    fi
    if grep -q $'\r' "$stderr"; then
        echo "$label: stderr holds a carriage return: $(tr '\r' '#' < "$stderr")"; return 1
    fi
    local got
    got=$(cat "$stderr")
    if [ "$exact" = 1 ]; then
        if [ "$got" != "$want" ]; then
            echo "$label: stderr differs: got \"$got\", expected \"$want\""; return 1
        fi
    elif [[ $got != "qvr $cmd: "* ]] || [[ $got != *"$expect"* ]]; then
        echo "$label: stderr \"$got\" does not start with \"qvr $cmd: \" and contain \"$expect\""; return 1
    fi
    local left
    left=$(find "$out" -mindepth 1 | head -3 | sed "s|^$out/||" | tr '\n' ' ')
    if [ -n "$left" ]; then
        echo "$label: left files behind: $left"; return 1
    fi
    return 0
}

# run_case ID FILE EXPECT_FILE ARGS_FILE FORMAT_DIR TEMPLATE...: runs one case's commands;
# prints "PASS ID" or "FAIL ID" and the reasons.
run_case() {
    local id=$1 file=$2 exp=$3 argsf=$4 fdir=$5
    shift 5
    local args=() reasons=() expect t words cmd text out argv w exact r
    [ -n "$argsf" ] && read -r -a args < "$argsf"
    expect=$(head -n 1 "$exp" | tr -d '\r')
    expect=${expect//@FILE@/$file}
    for t in "$@"; do
        read -r -a words <<< "$t"
        cmd=${words[0]}
        # The expect text may carry the "qvr info: " prefix; the comparison adds it.
        text=${expect#"qvr info: "}
        text=${text#"qvr $cmd: "}
        out=$WORK/out/$id/$cmd
        argv=()
        for w in "${words[@]}"; do
            case $w in
                @ARGS@) argv+=("${args[@]}") ;;
                *) w=${w//@FILE@/$file}; argv+=("${w//@OUT@/$out}") ;;
            esac
        done
        exact=0
        { [ "$cmd" = info ] || [ -f "$fdir/COMMAND" ]; } && exact=1
        if ! r=$(check_run "$cmd" "$cmd" "$exact" "$text" "$out" "${argv[@]}"); then
            reasons+=("$r")
        fi
    done
    if [ ${#reasons[@]} -eq 0 ]; then
        echo "PASS $id"
    else
        echo "FAIL $id"
        for r in "${reasons[@]}"; do echo "     $r"; done
    fi
}

JOBS=${BAD_INPUT_JOBS:-2}   # cases run at once (each command is a short process)
mkdir -p "$WORK/results"
n=0
for fdir in "$HERE"/*/; do
    fdir=${fdir%/}
    format=$(basename "$fdir")
    if [ -n "${BAD_INPUT_ONLY:-}" ] && [[ " $BAD_INPUT_ONLY " != *" $format "* ]]; then
        continue
    fi
    gen=
    if [ -f "$fdir/make-cases.sh" ]; then
        gen=$WORK/cases/$format
        mkdir -p "$gen"
        if ! bash "$fdir/make-cases.sh" "$gen" > "$WORK/make-cases-$format.log" 2>&1; then
            n=$((n + 1))
            { echo "FAIL $format/make-cases.sh"; echo "     $(tail -1 "$WORK/make-cases-$format.log")"; } \
                > "$WORK/results/$(printf %05d $n)"
            continue
        fi
    fi
    # The commands: a <format>/COMMAND file (one line of qvr arguments with @FILE@, @ARGS@ and
    # @OUT@: the case file, its .args words and the command's working folder), else the three
    # commands every volume reader serves.
    templates=()
    if [ -f "$fdir/COMMAND" ]; then
        while IFS= read -r t; do
            [ -n "$t" ] && [[ $t != \#* ]] && templates+=("$t")
        done < "$fdir/COMMAND"
    else
        templates=("info @ARGS@ @FILE@"
                   "convert @ARGS@ @FILE@ @OUT@/out.nrrd"
                   "render --volume @FILE@ @ARGS@ -o @OUT@/out.png")
    fi
    # The cases: every <case>.expect, committed or generated (once each; a generated file wins,
    # so a make-cases.sh may copy the committed .expect beside its case or write its own).
    mapfile -t names < <(for e in "$fdir"/*.expect ${gen:+"$gen"/*.expect}; do
                             [ -e "$e" ] && basename "$e" .expect; done | sort -u)
    for name in "${names[@]}"; do
        id=$format/$name
        n=$((n + 1))
        res=$WORK/results/$(printf %05d $n)
        file= exp= argsf=
        for d in $gen "$fdir"; do
            [ -z "$file" ] && file=$(case_file "$d" "$name")
            [ -z "$exp" ] && [ -f "$d/$name.expect" ] && exp=$d/$name.expect
            [ -z "$argsf" ] && [ -f "$d/$name.args" ] && argsf=$d/$name.args
        done
        if [ -z "$file" ]; then
            { echo "FAIL $id"; echo "     no single case file $name or $name.<ext> (committed or generated)"; } > "$res"
            continue
        fi
        while [ "$(jobs -rp | wc -l)" -ge "$JOBS" ]; do wait -n; done
        run_case "$id" "$file" "$exp" "$argsf" "$fdir" "${templates[@]}" > "$res" &
    done
done
wait

for r in "$WORK"/results/*; do
    [ -e "$r" ] || continue
    cat "$r"
    if head -1 "$r" | grep -q '^PASS'; then
        pass=$((pass + 1))
    else
        fail=$((fail + 1)); failed+=("$(head -1 "$r" | cut -d' ' -f2)")
    fi
done

echo "bad-input: $((pass + fail)) cases, $pass passed, $fail failed"
[ $fail -eq 0 ] || { echo "bad-input: FAIL: ${failed[*]}"; exit 1; }
exit 0
